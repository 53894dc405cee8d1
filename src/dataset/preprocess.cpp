#include "pcl_pwclo/dataset/preprocess.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "pcl_pwclo/dataset/ground_plane.h"
#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/logging.h"

namespace pcl_pwclo {

std::vector<std::uint32_t> validPointIndices(const Scan& scan, const PreprocessOptions& o) {
  std::vector<std::uint32_t> valid;
  valid.reserve(static_cast<std::size_t>(scan.rows()));
  GroundPlane plane;
  if (o.remove_ground && o.level_ground_cut) plane = fitGroundPlane(scan, o);
  for (Eigen::Index i = 0; i < scan.rows(); ++i) {
    const float x = scan(i, 0), y = scan(i, 1), z = scan(i, 2);
    if (!finiteInsideCrop(x, y, z, o)) continue;
    if (o.remove_ground && !(z - (plane.slope_x * x + plane.slope_y * y) >= o.ground_z_m)) continue;
    valid.push_back(static_cast<std::uint32_t>(i));
  }
  return valid;
}

PreprocessResult preprocess(const Scan& scan, const PreprocessOptions& o, Rng& rng, const std::string& source) {
  if (o.num_points <= 0) {
    throw Error("preprocess: num_points must be positive, got " + std::to_string(o.num_points));
  }
  std::vector<std::uint32_t> valid = validPointIndices(scan, o);
  const std::size_t n = static_cast<std::size_t>(o.num_points);
  if (valid.empty()) {
    throw Error(source + ": no usable point (" + std::to_string(scan.rows()) +
                " points, none finite inside the |x| < " + std::to_string(o.crop_x_m) + " m, |y| < " +
                std::to_string(o.crop_y_m) + " m crop and above the ground at z = " + std::to_string(o.ground_z_m) +
                " m); the scan is empty, all NaN, or the crop and "
                "ground options do not fit this sensor");
  }
  PreprocessResult result;
  result.valid_count = valid.size();
  std::vector<std::uint32_t> chosen;
  chosen.reserve(n);
  if (valid.size() >= n) {
    // Partial Fisher-Yates: the first n entries become a uniform sample without replacement.
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = i + static_cast<std::size_t>(rng.below(valid.size() - i));
      std::swap(valid[i], valid[j]);
    }
    chosen.assign(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(n));
  } else {
    // All valid points, then a with-replacement top-up (docs/spec/network-spec.md §3.3 step 7).
    result.with_replacement = true;
    warn(source + ": only " + std::to_string(valid.size()) +
         " points after cropping and ground "
         "removal, fewer than N = " +
         std::to_string(n) + "; sampling with replacement");
    chosen = valid;
    while (chosen.size() < n) chosen.push_back(valid[rng.below(valid.size())]);
  }
  result.points.resize(static_cast<Eigen::Index>(n), 3);
  for (std::size_t i = 0; i < n; ++i) {
    result.points.row(static_cast<Eigen::Index>(i)) = scan.row(chosen[i]).head<3>();
  }
  result.indices = std::move(chosen);
  return result;
}

namespace {
double clippedNormal(Rng& rng, double sigma, double clip) {
  return std::clamp(sigma * rng.normal(), -clip, clip);
}
}  // namespace

SE3 sensorToCameraAxes() {
  // Rows: camera x = -lidar y, camera y = -lidar z, camera z = lidar x.
  SE3 C = SE3::Identity();
  C.topLeftCorner<3, 3>() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return C;
}

SE3 sampleAugmentation(const AugmentationOptions& o, Rng& rng) {
  constexpr double kQuarterPi = 0.78539816339744830962;
  // The draw order of the released code: angles (x, y, z), then translations (x, y, z).
  const double ax = clippedNormal(rng, o.pitch_sigma, o.pitch_clip) * kQuarterPi;
  const double ay = clippedNormal(rng, o.yaw_sigma, o.yaw_clip) * kQuarterPi;
  const double az = clippedNormal(rng, o.roll_sigma, o.roll_clip) * kQuarterPi;
  const Vec3 t(clippedNormal(rng, o.tx_sigma_m, o.tx_clip_m), clippedNormal(rng, o.ty_sigma_m, o.ty_clip_m),
               clippedNormal(rng, o.tz_sigma_m, o.tz_clip_m));
  const Mat3 R = (Eigen::AngleAxisd(ax, Vec3::UnitX()) * Eigen::AngleAxisd(ay, Vec3::UnitY()) *
                  Eigen::AngleAxisd(az, Vec3::UnitZ()))
                     .toRotationMatrix();
  const SE3 T_cam = makeSE3(R, t);
  const SE3 C = sensorToCameraAxes();
  return inverse(C) * T_cam * C;
}

namespace {
template <typename Rows>
void transformXyz(Rows& rows, const SE3& T) {
  const Mat3 R = T.topLeftCorner<3, 3>();
  const Vec3 t = T.topRightCorner<3, 1>();
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    const Vec3 p = rows.row(i).template head<3>().template cast<double>().transpose();
    rows.row(i).template head<3>() = (R * p + t).template cast<float>().transpose();
  }
}
}  // namespace

void transformPoints(Points& points, const SE3& T) {
  transformXyz(points, T);
}

void transformScan(Scan& scan, const SE3& T) {
  transformXyz(scan, T);
}

Points mirroredY(Points points) {
  points.col(1) = -points.col(1);
  return points;
}

SE3 augmentPair(Points& pc1, const SE3& T_gt, const SE3& T_aug) {
  transformPoints(pc1, T_aug);
  return T_gt * inverse(T_aug);
}

}  // namespace pcl_pwclo
