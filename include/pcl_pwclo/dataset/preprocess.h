// Scan preprocessing and training augmentation of PWCLO-Net (paper, "Data Preprocessing" and
// "Data Augmentation"; docs/spec/network-spec.md §3.3-§3.4), in the sensor frame
// (x forward, y left, z up).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "pcl_pwclo/dataset/scan.h"
#include "pcl_pwclo/util/geometry.h"
#include "pcl_pwclo/util/random.h"

namespace pcl_pwclo {

struct PreprocessOptions {
  double crop_x_m = 30.0;     ///< keep |x| < crop_x_m
  double crop_y_m = 30.0;     ///< keep |y| < crop_y_m
  bool remove_ground = true;  ///< drop points below ground_z_m
  double ground_z_m = -1.18;  ///< 0.55 m above the road for a sensor 1.73 m high (HDL-64E in KITTI)
  /// Not in the paper (default off): tilt the cut plane parallel to the road plane fitted to the
  /// scan (pcl_pwclo::fitGroundPlane), keeping its height ground_z_m under the sensor: keep
  /// z - (slope_x x + slope_y y) >= ground_z_m. The paper's cut is level in the sensor frame, so
  /// between two scans whose pitch or roll differ it cuts the scene along two different planes,
  /// and the cut edges say "no tilt" (docs/network.md, "Level ground cut").
  bool level_ground_cut = false;
  int num_points = 8192;  ///< N, the points fed to the network
};

struct PreprocessResult {
  Points points;                       ///< exactly num_points rows (x y z)
  std::vector<std::uint32_t> indices;  ///< the scan row of each sampled point (labels follow it)
  std::size_t valid_count = 0;         ///< points that passed the finite / crop / ground filters
  bool with_replacement = false;       ///< true when valid_count < num_points (a warning was issued)
};

/// Filters (finite, crop, ground) and samples exactly `num_points` points: without replacement
/// when there are enough valid points, else all of them plus a with-replacement top-up (and a
/// warning naming `source`). Deterministic for a given rng state. Throws pcl_pwclo::Error when no
/// point survives the filters (an empty or all-NaN scan), naming `source`.
PreprocessResult preprocess(const Scan& scan, const PreprocessOptions& options, Rng& rng,
                            const std::string& source = "scan");

/// True for a finite point inside the |x| < crop_x_m, |y| < crop_y_m crop (the first two filters of
/// validPointIndices; fitGroundPlane's candidates pass them too).
inline bool finiteInsideCrop(float x, float y, float z, const PreprocessOptions& o) {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && std::abs(x) < o.crop_x_m &&
         std::abs(y) < o.crop_y_m;
}

/// The indices of the points that pass the finite / crop / ground filters, in scan order.
std::vector<std::uint32_t> validPointIndices(const Scan& scan, const PreprocessOptions& options);

/// Augmentation parameters (docs/spec/network-spec.md §3.4), in the paper's camera-frame terms:
/// each angle is clip(sigma * randn, +-clip) * pi / 4 (sigma and clip given before the pi/4
/// factor), R = Rx Ry Rz; each translation clip(sigma * randn, +-clip) metres.
struct AugmentationOptions {
  double pitch_sigma = 0.01, pitch_clip = 0.02;  ///< about camera x (lateral)
  double yaw_sigma = 0.05, yaw_clip = 0.1;       ///< about camera y (vertical)
  double roll_sigma = 0.01, roll_clip = 0.02;    ///< about camera z (forward)
  double tx_sigma_m = 0.1, tx_clip_m = 0.2;      ///< camera x (lateral)
  double ty_sigma_m = 0.05, ty_clip_m = 0.15;    ///< camera y (vertical)
  double tz_sigma_m = 0.5, tz_clip_m = 1.0;      ///< camera z (forward)
  /// Not in the paper (pwclo_train --augment-before-crop): move the whole raw scan 1 before the
  /// crop and the ground cut, not the preprocessed PC1 after them. The paper's order moves PC1's
  /// crop box and ground-cut plane with it, so their edges tell the augmentation apart from a real
  /// motion, in which both clouds are cut in their own frames (docs/network.md, "Augmentation
  /// order"). Draws the same numbers, before the point sampling instead of after it.
  bool before_crop = false;
  /// Not in the paper (pwclo_train --mirror-augmentation): with probability 1/2 a training pair is
  /// mirrored left-right, both clouds (sensor y -> -y) and the ground truth with them
  /// (T -> M T M, M = diag(1, -1, 1): the yaw and the lateral motion change sign), after the
  /// paper's augmentation. A mirrored world is as real as the world (a road driven on the other
  /// side, a sensor spinning the other way), so the network sees every left turn as often as the
  /// right one and a yaw bias learned from one-sided scenes has nothing to feed on
  /// (docs/network.md, "Mirrored training pairs"). One draw a pair, after the others, so the
  /// stream of a run without it is unchanged.
  bool mirror = false;
  /// Not in the paper (pwclo_train --mount-yaw-augmentation): every training pair is seen by a
  /// sensor turned on its mount by a yaw drawn uniformly in [-180, 180) deg: both raw clouds are
  /// turned about z before the crop, the ground truth conjugated (T -> M T M^-1), so that the
  /// motion in the sensor frame points any way, as for a sensor mounted backwards or sideways
  /// (docs/network.md, "Mount yaw augmentation"). One draw a pair, before the others, made only
  /// when it is on, so the stream of a run without it is unchanged.
  bool mount_yaw = false;
  /// Not in the paper (pwclo_train --max-frame-gap): each training pair is scan j with scan j - g,
  /// g drawn uniformly in 1..max_frame_gap (frame 0 where j < g), so that the network sees the
  /// motions of keyframes and low frame rates (several metres a pair) as well as the sequence's own
  /// (docs/network.md, "Frame gaps"). 1: the paper's consecutive pairs, and no draw.
  int max_frame_gap = 1;
};

/// The points mirrored across the sensor's x-z plane (y -> -y): the frame of pcl_pwclo::mirrorY, so a
/// pair mirrored as mirroredY(PC1), mirroredY(PC2) has the ground truth mirrorY(T).
Points mirroredY(Points points);

/// Draws T_aug and returns it in the sensor frame (the camera axes mapped to the sensor's:
/// camera x = -lidar y, camera y = -lidar z, camera z = lidar x).
SE3 sampleAugmentation(const AugmentationOptions& options, Rng& rng);

/// The fixed axis permutation from sensor-frame to camera-frame axes (no offset; not Tr).
SE3 sensorToCameraAxes();

/// Applies the augmentation to PC1 in place (p <- T_aug p) and returns the new ground truth
/// T * T_aug^-1 (docs/spec/network-spec.md §3.4: PC1 <- T_aug PC1, T_gt = T_diff T_aug^-1).
SE3 augmentPair(Points& pc1, const SE3& T_gt, const SE3& T_aug);

/// Applies a rigid transform to points in place, in double precision.
void transformPoints(Points& points, const SE3& T);
/// The same for a scan's x y z (the other columns kept).
void transformScan(Scan& scan, const SE3& T);

}  // namespace pcl_pwclo
