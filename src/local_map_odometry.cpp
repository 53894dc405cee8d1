#include "pcl_pwclo/local_map_odometry.h"

#include <algorithm>
#include <string>
#include <vector>

#include "pcl_pwclo/geometric/deskew.h"
#include "pcl_pwclo/impl/input_points.hpp"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {
namespace {

/// The cloud deskewed (geometric::SweepDeskew) with the motion of one revolution.
LocalMapOdometry::Cloud::ConstPtr deskewed(const LocalMapOdometry::Cloud& cloud, const SE3& motion) {
  const geometric::SweepDeskew deskew(motion);
  LocalMapOdometry::Cloud::Ptr out(new LocalMapOdometry::Cloud(cloud));
  for (auto& p : *out) p.getVector3fMap() = deskew(p.getVector3fMap());
  return out;
}

}  // namespace

namespace {

/// The adaptive threshold's floor: the refinement's coarse pass (its precise pass when it has none).
pcl_pwclo::geometric::AdaptiveThreshold thresholdFor(const RefinementOptions& o) {
  pcl_pwclo::geometric::AdaptiveThresholdOptions t;
  t.min_m = std::max(o.coarse_max_correspondence_m, o.max_correspondence_m);
  t.max_m = std::max(t.max_m, t.min_m);
  return pcl_pwclo::geometric::AdaptiveThreshold(t);
}

}  // namespace

LocalMapOdometry::LocalMapOdometry() : threshold_(thresholdFor(RefinementOptions{})) {
  network_.setRefinement(Refinement::kNone);  // the map's refinement is refinement_
}

double LocalMapOdometry::getCoarseDistance() const {
  return adaptive_ ? threshold_.threshold() : threshold_.options().min_m;
}
LocalMapOdometry::~LocalMapOdometry() = default;

void LocalMapOdometry::setRefinementOptions(const RefinementOptions& o) {
  if (o.method == Refinement::kPclGICP) {
    throw pcl_pwclo::Error(
        "LocalMapOdometry: the registration against the map needs this project's gicp, vgicp or "
        "point-to-plane, not pcl-gicp");
  }
  refinement_.setOptions(o);
  refine_options_ = o;
  threshold_ = thresholdFor(o);
}

void LocalMapOdometry::setMapOptions(const pcl_pwclo::geometric::LocalMapOptions& o) {
  map_ = pcl_pwclo::geometric::LocalMap(o);
}

void LocalMapOdometry::setInsertWeight(float w) {
  if (!(w >= 0.0f && w <= 1.0f))
    throw pcl_pwclo::Error("LocalMapOdometry: the insertion weight must be in [0, 1], got " + std::to_string(w));
  insert_weight_ = w;
}

void LocalMapOdometry::reset() {
  map_.clear();
  threshold_.clear();
  has_previous_ = false;
  converged_ = false;
  start_ = -1;
  pose_ = motion_ = pcl_pwclo::SE3::Identity();
}

Eigen::Matrix4f LocalMapOdometry::registerScan(const Cloud::ConstPtr& scan) {
  if (!scan || scan->empty()) throw pcl_pwclo::Error("LocalMapOdometry::registerScan: the scan is empty");
  // The points the network's registration takes (finite, beyond its minimum range), deskewed with
  // the last motion when asked: then the network and the map both see the deskewed scan.
  const bool deskew = deskew_ && has_previous_;
  auto points = detail::toXYZ(*scan, detail::usableRows(*scan, nullptr, network_.getMinimumRange(), "scan"));
  if (deskew) points = deskewed(*points, motion_);
  refinement_.setSource(points);
  if (!has_previous_) {  // the pose, motion and start are still reset()'s
    network_.setInputTarget(scan);
    map_.insert(refinement_.sourceGeometry(), pcl_pwclo::SE3::Identity());
    has_previous_ = converged_ = true;
    return getPose();
  }
  // The network on the pair as given, deskewed when asked, never pre-warped (docs/benchmarks.md:
  // the shipped model is not trained on pre-warped pairs).
  network_.setInputSource(deskew ? points : scan);
  Cloud aligned;
  network_.align(aligned);
  const pcl_pwclo::SE3 net =
      network_.hasConverged() ? pcl_pwclo::SE3(network_.getFinalTransformation().cast<double>()) : motion_;
  const std::vector<float> weights = refinement_.maskWeights(*network_.getEmbeddingMask());
  const pcl_pwclo::SE3 from_network = pose_ * net, from_velocity = pose_ * motion_;
  std::vector<Eigen::Matrix4f> others{from_velocity.cast<float>()};
  if (network_.getGuessWarpedStart() && warpedStartWanted(net, motion_)) {
    network_.align(aligned, motion_.cast<float>());  // the guess pre-warps: the network has no refinement
    if (network_.hasConverged())
      others.push_back((pose_ * pcl_pwclo::SE3(network_.getFinalTransformation().cast<double>())).cast<float>());
  }
  RefinementOptions o = refine_options_;
  o.coarse_max_correspondence_m = getCoarseDistance();
  refinement_.setOptions(o);  // the pairing distances only: the prepared source stays
  const MaskWeightedRefinement::Result r =
      refinement_.refineAgainst(map_.geometry(), from_network.cast<float>(), weights, others);
  if (r.valid) {
    const Eigen::Matrix4f start = r.start == 0 ? Eigen::Matrix4f(from_network.cast<float>()) : others[r.start - 1];
    threshold_.update(pcl_pwclo::inverse(start.cast<double>()) * r.transform.cast<double>());
  }
  converged_ = r.valid;
  start_ = r.valid ? r.start : -1;
  // Re-orthonormalised: the float transforms' rounding would otherwise add up scan after scan (the
  // network refuses a pre-warp whose rotation is off by more than 1e-6).
  const pcl_pwclo::SE3 pose =
      pcl_pwclo::orthonormalize(r.valid ? pcl_pwclo::SE3(r.transform.cast<double>()) : from_network);
  motion_ = pcl_pwclo::inverse(pose_) * pose;
  pose_ = pose;
  map_.insert(refinement_.sourceGeometry(), pose_, weights, insert_weight_);
  network_.swapSourceAndTarget();  // this scan, encoded once, is the next pair's target
  return getPose();
}

LocalMapOdometry::Cloud::Ptr LocalMapOdometry::getMap() const {
  Cloud::Ptr cloud(new Cloud);
  if (map_.empty()) return cloud;
  const pcl_pwclo::Points& pts = map_.geometry().points();
  cloud->resize(std::size_t(pts.rows()));
  for (Eigen::Index i = 0; i < pts.rows(); ++i) (*cloud)[std::size_t(i)].getVector3fMap() = pts.row(i).transpose();
  return cloud;
}

}  // namespace pcl_pwclo
