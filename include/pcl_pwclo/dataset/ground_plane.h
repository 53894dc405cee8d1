// The road plane under the sensor, fitted to a scan's low points, for the level ground cut
// (PreprocessOptions::level_ground_cut; not in the paper; docs/network.md, "Level ground cut").
#pragma once

#include <cstddef>

#include "pcl_pwclo/dataset/scan.h"
#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo {

struct PreprocessOptions;

/// The road as z = slope_x * x + slope_y * y + height (sensor frame, metres).
struct GroundPlane {
  double slope_x = 0.0, slope_y = 0.0, height = 0.0;
  std::size_t inliers = 0;  ///< points within kGroundInlierM of the plane at the last fit
  bool fitted = false;      ///< false: too few low points or too steep; the slopes are then 0

  /// The unit normal pointing up, (-slope_x, -slope_y, 1) normalised.
  Vec3 normal() const { return Vec3(-slope_x, -slope_y, 1.0).normalized(); }
};

/// Points within this distance of the plane count as road in the fit.
inline constexpr double kGroundInlierM = 0.15;
/// The fit is refused (slopes 0) with fewer inliers than this, or a tilt above kGroundMaxTiltDeg.
inline constexpr std::size_t kGroundMinInliers = 50;
inline constexpr double kGroundMaxTiltDeg = 10.0;

/// Least squares of z = a x + b y + c over the finite points inside the crop that lie below the
/// ground cut (z < options.ground_z_m, the points the paper's cut drops: mostly road) and less
/// than 1.5 m under it, then three times over those within kGroundInlierM of the last plane
/// (curbs, low objects and multipath fall out). The band selects by z, so a road tilted by much
/// more than atan(1.5 m / the crop's half-width) is seen only in part.
GroundPlane fitGroundPlane(const Scan& scan, const PreprocessOptions& options);

/// Pitch, roll and height from the road (RegistrationOptions::ground_alignment; not in the paper,
/// the ground step of LeGO-LOAM, Shan and Englot, IROS 2018): `T` (source -> target) turned by the
/// smallest rotation that brings T's image of the source's road normal onto the target's (about
/// the target's origin), and its translation along the target's normal set so that the source's
/// road lands on the target's. The rotation about the road normal (yaw) and the translation
/// along the road stay T's. Both planes must be fitted (GroundPlane::fitted); otherwise T is
/// returned unchanged.
SE3 alignToGround(const SE3& T, const GroundPlane& source, const GroundPlane& target);

}  // namespace pcl_pwclo
