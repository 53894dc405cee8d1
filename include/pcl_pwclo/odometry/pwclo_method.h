// PWCLO-Net as a scan-to-scan odometry method, through PWCLORegistration with swap reuse: each
// scan is converted, sampled and encoded once (as source), then becomes the next pair's target.
#pragma once

#include <memory>

#include "pcl_pwclo/odometry/odometry_method.h"
#include "pcl_pwclo/refinement.h"
#include "pcl_pwclo/registration.h"
#include "pcl_pwclo/registration_core.h"

namespace pcl_pwclo {

/// The network's settings of `options` on `reg` (model, the shipped one when empty; device,
/// threads, seed, crop, ground removal, level ground cut, points), then the model loaded (a bad
/// path fails here, and the first pair does not pay the load). The odometry methods' common setup.
void configureNetwork(PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ>& reg, const RegistrationOptions& options);

/// `options` as for PWCLORegistration; `iterations` network runs per pair (setMaximumIterations);
/// `refinement` the geometric refinement after the network (setRefinementOptions; none by default).
std::unique_ptr<OdometryMethod> makePwcloMethod(const RegistrationOptions& options, int iterations = 1,
                                                const RefinementOptions& refinement = {});

}  // namespace pcl_pwclo
