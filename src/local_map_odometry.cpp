#include "pcl_pwclo/local_map_odometry.h"

#include <cmath>
#include <string>
#include <vector>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {
namespace {

/// The finite points of `scan` at least min_range_m from the sensor (as PWCLORegistration takes them).
LocalMapOdometry::Cloud::Ptr usable(const LocalMapOdometry::Cloud& scan, double min_range_m) {
  LocalMapOdometry::Cloud::Ptr out(new LocalMapOdometry::Cloud);
  out->reserve(scan.size());
  const float min2 = float(min_range_m * min_range_m);
  for (const auto& p : scan) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && p.getVector3fMap().squaredNorm() >= min2)
      out->push_back(p);
  }
  return out;
}

}  // namespace

LocalMapOdometry::LocalMapOdometry() {
  network_.setRefinement(Refinement::kNone);
  refinement_.setOptions(RefinementOptions{});
}
LocalMapOdometry::~LocalMapOdometry() = default;

void LocalMapOdometry::setRefinementOptions(const RefinementOptions& o) {
  if (o.method == Refinement::kPclGICP) {
    throw pwclo::Error(
        "LocalMapOdometry: the registration against the map needs this project's gicp, vgicp or "
        "point-to-plane, not pcl-gicp");
  }
  refinement_.setOptions(o);
}

void LocalMapOdometry::setMapOptions(const pwclo::geometric::LocalMapOptions& o) {
  map_ = pwclo::geometric::LocalMap(o);
}

void LocalMapOdometry::setInsertWeight(float w) {
  if (!(w >= 0.0f && w <= 1.0f))
    throw pwclo::Error("LocalMapOdometry: the insertion weight must be in [0, 1], got " + std::to_string(w));
  insert_weight_ = w;
}

void LocalMapOdometry::reset() {
  map_.clear();
  has_previous_ = false;
  converged_ = false;
  start_ = -1;
  pose_ = motion_ = pwclo::SE3::Identity();
}

Eigen::Matrix4f LocalMapOdometry::registerScan(const Cloud::ConstPtr& scan) {
  if (!scan || scan->empty()) throw pwclo::Error("LocalMapOdometry::registerScan: the scan is empty");
  const Cloud::Ptr points = usable(*scan, network_.getMinimumRange());
  refinement_.setSource(points);
  if (!has_previous_) {
    network_.setInputTarget(scan);
    map_.insert(refinement_.sourceGeometry(), pwclo::SE3::Identity());
    has_previous_ = converged_ = true;
    start_ = -1;
    pose_ = motion_ = pwclo::SE3::Identity();
    return getPose();
  }
  // The network on the raw pair (docs/benchmarks.md: the shipped model is not trained on pre-warped pairs).
  network_.setInputSource(scan);
  Cloud aligned;
  network_.align(aligned);
  const pwclo::SE3 net =
      network_.hasConverged() ? pwclo::SE3(network_.getFinalTransformation().cast<double>()) : motion_;
  const std::vector<float> weights = refinement_.maskWeights(*network_.getEmbeddingMask());
  const pwclo::SE3 from_network = pose_ * net, from_velocity = pose_ * motion_;
  const MaskWeightedRefinement::Result r = refinement_.refineAgainst(
      map_.geometry(), from_network.cast<float>(), weights, {Eigen::Matrix4f(from_velocity.cast<float>())});
  converged_ = r.valid;
  start_ = r.valid ? r.start : -1;
  const pwclo::SE3 pose = r.valid ? pwclo::SE3(r.transform.cast<double>()) : from_network;
  motion_ = pwclo::inverse(pose_) * pose;
  pose_ = pose;
  map_.insert(refinement_.sourceGeometry(), pose_, weights, insert_weight_);
  network_.swapSourceAndTarget();  // this scan, encoded once, is the next pair's target
  return getPose();
}

LocalMapOdometry::Cloud::Ptr LocalMapOdometry::getMap() const {
  Cloud::Ptr cloud(new Cloud);
  if (map_.empty()) return cloud;
  const pwclo::Points& pts = map_.geometry().points();
  cloud->resize(std::size_t(pts.rows()));
  for (Eigen::Index i = 0; i < pts.rows(); ++i) (*cloud)[std::size_t(i)].getVector3fMap() = pts.row(i).transpose();
  return cloud;
}

}  // namespace pcl_pwclo
