// Explicit instantiation of PWCLORegistration for the common point types.
#define PWCLO_REGISTRATION_CPP_
#include "pcl_pwclo/registration.h"

template class pcl_pwclo::PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ>;
template class pcl_pwclo::PWCLORegistration<pcl::PointXYZI, pcl::PointXYZI>;
template class pcl_pwclo::PWCLORegistration<pcl::PointNormal, pcl::PointNormal>;
template class pcl_pwclo::PWCLORegistration<pcl::PointXYZRGB, pcl::PointXYZRGB>;
