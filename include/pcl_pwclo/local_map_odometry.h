// LocalMapOdometry: scan-to-map LiDAR odometry with PWCLO-Net's estimate as the prediction.
//
//   pcl_pwclo::LocalMapOdometry odometry;          // the shipped model
//   for (const auto& scan : scans) {               // pcl::PointCloud<pcl::PointXYZ>::ConstPtr, sensor frame
//     Eigen::Matrix4f pose = odometry.registerScan(scan);   // scan -> the first scan's frame
//   }
//
// Per scan: the network registers it against the previous scan (the raw pair, PWCLORegistration
// with Refinement::kNone); its estimate composed onto the last pose is the first start, the
// constant-velocity motion the second; where the two disagree (warpedStartWanted), the network's
// estimate on the scan warped by the constant-velocity motion the third. This project's mask-weighted GICP
// (refinement.h) then registers the scan's downsampled points against a local map of the last scans
// (geometric/local_map.h) from both starts, the better fit kept, and the scan's points whose
// embedding-mask weight (paper Sec. 3.4) is at least the insertion weight go into the map, so
// that what the network marks as moving stays out of it. No initial guess is needed.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <memory>

#include "pcl_pwclo/geometric/adaptive_threshold.h"
#include "pcl_pwclo/geometric/local_map.h"
#include "pcl_pwclo/refinement.h"
#include "pcl_pwclo/registration.h"

namespace pcl_pwclo {

class LocalMapOdometry {
 public:
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;

  LocalMapOdometry();
  ~LocalMapOdometry();

  /// The network's registration, for its settings (model, device, threads, crop, ground removal,
  /// minimum range, seed); its own refinement stays off (the map's is setRefinementOptions).
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ>& network() { return network_; }
  const PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ>& network() const { return network_; }
  /// The registration against the map (RefinementOptions; method kNone: the network alone).
  /// Throws pcl_pwclo::Error for a bad value or Refinement::kPclGICP.
  void setRefinementOptions(const RefinementOptions& o);
  const RefinementOptions& getRefinementOptions() const { return refine_options_; }
  /// The map (geometric::LocalMapOptions); clears it. Throws pcl_pwclo::Error for a bad value.
  void setMapOptions(const pcl_pwclo::geometric::LocalMapOptions& o);
  const pcl_pwclo::geometric::LocalMapOptions& getMapOptions() const { return map_.options(); }
  /// Points with a mask weight below this stay out of the map (in [0, 1]; default 0.5).
  void setInsertWeight(float w);
  float getInsertWeight() const { return insert_weight_; }
  /// Deskew each scan before its registration against the map (geometric::SweepDeskew with the
  /// last motion: constant velocity over the sweep), for a spinning sensor's uncompensated sweeps.
  /// Off by default (KITTI's and most drivers' scans are compensated already).
  void setDeskew(bool on) { deskew_ = on; }
  bool getDeskew() const { return deskew_; }
  /// The adaptive threshold (geometric/adaptive_threshold.h; default off): the first pass against
  /// the map pairs points up to 3 sigma of the recent corrections (how far each scan's registration
  /// moved it from its winning start), at least the refinement's coarse distance and at most
  /// AdaptiveThresholdOptions::max_m; off: the refinement's coarse distance always. Measured on
  /// validation: the same at 10 Hz, worse on keyframes 3-4 m apart (docs/geometric-registration.md,
  /// "The local map").
  void setAdaptiveThreshold(bool on) { adaptive_ = on; }
  bool getAdaptiveThreshold() const { return adaptive_; }
  /// The first pass's pairing distance the next scan gets (m).
  double getCoarseDistance() const;
  /// The guess-warped start is network().setGuessWarpedStart (default true): where the network's
  /// estimate and the constant-velocity motion disagree, the network also registers the scan warped
  /// by the motion, a third start.

  /// Registers the next scan (sensor frame); returns its pose in the first scan's frame (the
  /// identity for the first). Throws pcl_pwclo::Error as PWCLORegistration::align does.
  Eigen::Matrix4f registerScan(const Cloud::ConstPtr& scan);
  Eigen::Matrix4f getPose() const { return pose_.cast<float>(); }
  /// The last scan's motion: maps it into the previous scan's frame (PCL's direction).
  Eigen::Matrix4f getLastMotion() const { return motion_.cast<float>(); }
  /// Whether the last scan's registration against the map was valid (else its pose is the
  /// network's prediction); which start won (0 the network's, 1 constant velocity, 2 the network's
  /// from the warped scan; -1 none).
  bool hasConverged() const { return converged_; }
  int getStart() const { return start_; }

  /// The map's points in the first scan's frame, and their count.
  Cloud::Ptr getMap() const;
  std::size_t getMapSize() const { return map_.size(); }
  /// Forgets the trajectory and the map (the next scan starts a new sequence).
  void reset();

 private:
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> network_;
  MaskWeightedRefinement refinement_;
  pcl_pwclo::geometric::LocalMap map_;
  float insert_weight_ = 0.5f;
  bool deskew_ = false;
  bool adaptive_ = false;
  RefinementOptions refine_options_;  // as set: the coarse distance of each scan is getCoarseDistance()
  pcl_pwclo::geometric::AdaptiveThreshold threshold_;
  bool has_previous_ = false, converged_ = false;
  int start_ = -1;
  pcl_pwclo::SE3 pose_ = pcl_pwclo::SE3::Identity(), motion_ = pcl_pwclo::SE3::Identity();
};

}  // namespace pcl_pwclo
