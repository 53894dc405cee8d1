// Scan-to-map odometry (LocalMapOdometry) as an odometry method for pwclo_odometry --map: the
// network's estimate and constant velocity as the starts, a local map as the target; the runner's
// guess is not used (the method predicts for itself).
#pragma once

#include <memory>

#include "pcl_pwclo/geometric/local_map.h"
#include "pcl_pwclo/odometry/odometry_method.h"
#include "pcl_pwclo/refinement.h"
#include "pcl_pwclo/registration_core.h"

namespace pcl_pwclo {

/// `options` as for PWCLORegistration (the network); `refinement` the registration against the
/// map; `map` the local map's; `insert_weight` and `deskew` LocalMapOdometry::setInsertWeight's and setDeskew's.
std::unique_ptr<OdometryMethod> makeLocalMapMethod(const RegistrationOptions& options,
                                                   const RefinementOptions& refinement,
                                                   const pcl_pwclo::geometric::LocalMapOptions& map,
                                                   float insert_weight, bool deskew = false);

}  // namespace pcl_pwclo
