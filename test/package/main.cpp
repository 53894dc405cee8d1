// Ten lines of a downstream user: the registration through the installed package.
#include <pcl_pwclo/registration.h>

#include <iostream>

int main() {
  pcl_pwclo::PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  std::cout << reg.getClassName() << " crop " << reg.getOptions().preprocess.crop_x_m << " m" << std::endl;
  return reg.getClassName() == "PWCLORegistration" ? 0 : 1;
}
