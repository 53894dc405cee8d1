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

/// The map mode's own settings (LocalMapOdometry's setters of the same names).
struct LocalMapSettings {
  pcl_pwclo::geometric::LocalMapOptions map;
  float insert_weight = 0.5f;
  bool deskew = false;
  bool adaptive_threshold = false;
};

/// `options` as for PWCLORegistration (the network); `refinement` the registration against the
/// map; `settings` the map mode's.
std::unique_ptr<OdometryMethod> makeLocalMapMethod(const RegistrationOptions& options,
                                                   const RefinementOptions& refinement,
                                                   const LocalMapSettings& settings);

}  // namespace pcl_pwclo
