#include "pcl_pwclo/odometry/pcl_baselines.h"

#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/ndt.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Finite points within range, voxel-downsampled.
pcl::PointCloud<pcl::PointXYZ>::Ptr downsample(const pcl_pwclo::Scan& scan, const BaselineOptions& o) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr raw(new pcl::PointCloud<pcl::PointXYZ>);
  raw->reserve(static_cast<std::size_t>(scan.rows()));
  const double r2 = o.max_range_m > 0 ? o.max_range_m * o.max_range_m : INFINITY;
  for (Eigen::Index i = 0; i < scan.rows(); ++i) {
    const float x = scan(i, 0), y = scan(i, 1), z = scan(i, 2);
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
    if (double(x) * x + double(y) * y + double(z) * z > r2) continue;
    raw->push_back(pcl::PointXYZ(x, y, z));
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setLeafSize(float(o.voxel_m), float(o.voxel_m), float(o.voxel_m));
  grid.setInputCloud(raw);
  grid.filter(*out);
  return out;
}

/// Scan-to-scan odometry with a PCL registration `Reg` over point type `PointT`: the previous
/// scan's preprocessed cloud is kept and becomes the next target.
template <typename PointT, typename Reg>
class PclOdometry : public OdometryMethod {
 public:
  using Cloud = pcl::PointCloud<PointT>;
  using Prepare = std::function<typename Cloud::Ptr(const pcl_pwclo::Scan&)>;

  PclOdometry(std::string name, std::string params, std::shared_ptr<Reg> reg, Prepare prepare)
      : name_(std::move(name)), params_(std::move(params)), reg_(std::move(reg)), prepare_(std::move(prepare)) {}

  std::string name() const override { return name_; }
  std::string parameters() const override { return params_; }
  void reset() override { previous_.reset(); }

  pcl_pwclo::SE3 next(const pcl_pwclo::Scan& scan, const pcl_pwclo::SE3& guess, FrameTiming& timing,
                      bool& converged) override {
    auto t0 = Clock::now();
    typename Cloud::Ptr current = prepare_(scan);
    timing.preprocess_ms = msSince(t0);
    timing.register_ms = 0.0;
    if (current->size() < 10) {
      throw pcl_pwclo::Error(name_ + ": only " + std::to_string(current->size()) +
                             " points after downsampling; the scan is empty or nearly so");
    }
    if (!previous_) {
      previous_ = current;
      converged = true;
      return pcl_pwclo::SE3::Identity();
    }
    t0 = Clock::now();
    reg_->setInputSource(current);
    reg_->setInputTarget(previous_);
    Cloud aligned;
    reg_->align(aligned, guess.cast<float>());
    timing.register_ms = msSince(t0);
    converged = reg_->hasConverged();
    previous_ = current;
    return reg_->getFinalTransformation().template cast<double>();
  }

 private:
  std::string name_, params_;
  std::shared_ptr<Reg> reg_;
  Prepare prepare_;
  typename Cloud::Ptr previous_;
};

/// The error for a method name that is not one of baselineNames().
pcl_pwclo::Error unknownMethod(const std::string& name) {
  std::string list;
  for (const auto& n : baselineNames()) list += (list.empty() ? "" : ", ") + n;
  return pcl_pwclo::Error("unknown method '" + name + "'; choose one of " + list);
}

std::string describe(const BaselineOptions& o, const std::string& extra) {
  std::ostringstream s;
  s << "voxel " << o.voxel_m << " m, " << extra << ", PCL " << PCL_VERSION_PRETTY << ", 1 thread";
  return s.str();
}

}  // namespace

pcl::PointCloud<pcl::PointNormal>::Ptr estimateNormals(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, int k) {
  pcl::PointCloud<pcl::Normal> normals;
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  ne.setKSearch(k);
  ne.compute(normals);
  pcl::PointCloud<pcl::PointNormal>::Ptr out(new pcl::PointCloud<pcl::PointNormal>);
  out->reserve(cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    const auto& n = normals[i];
    if (!std::isfinite(n.normal_x)) continue;  // too few neighbours for a plane
    pcl::PointNormal p;
    p.x = (*cloud)[i].x;
    p.y = (*cloud)[i].y;
    p.z = (*cloud)[i].z;
    p.normal_x = n.normal_x;
    p.normal_y = n.normal_y;
    p.normal_z = n.normal_z;
    p.curvature = n.curvature;
    out->push_back(p);
  }
  return out;
}

std::unique_ptr<OdometryMethod> makeBaseline(const std::string& name, const BaselineOptions& o) {
  auto xyz = [o](const pcl_pwclo::Scan& s) { return downsample(s, o); };
  std::ostringstream common;
  common << "max correspondence " << o.max_correspondence_m << " m, max " << o.max_iterations << " iterations, epsilon "
         << o.transformation_epsilon;
  if (name == "icp") {
    auto reg = std::make_shared<pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>>();
    applyCorrespondenceOptions(*reg, o);
    return std::make_unique<PclOdometry<pcl::PointXYZ, decltype(reg)::element_type>>(
        name, describe(o, "point-to-point, " + common.str()), reg, xyz);
  }
  if (name == "icp_plane") {
    auto reg = std::make_shared<pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal>>();
    applyCorrespondenceOptions(*reg, o);
    const int k = o.normal_k;
    auto prep = [o, k](const pcl_pwclo::Scan& s) { return estimateNormals(downsample(s, o), k); };
    return std::make_unique<PclOdometry<pcl::PointNormal, decltype(reg)::element_type>>(
        name,
        describe(o, "point-to-plane (normals from " + std::to_string(k) + " neighbours, timed as preprocessing), " +
                        common.str()),
        reg, prep);
  }
  if (name == "gicp") {
    auto reg = std::make_shared<pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>>();
    applyCorrespondenceOptions(*reg, o);
    return std::make_unique<PclOdometry<pcl::PointXYZ, decltype(reg)::element_type>>(
        name, describe(o, "GICP (covariances from 20 neighbours, BFGS), " + common.str()), reg, xyz);
  }
  if (name == "ndt") {
    auto reg = std::make_shared<pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ>>();
    applyNdtOptions(*reg, o);
    std::ostringstream p;
    p << "NDT resolution " << o.ndt_resolution_m << " m, step " << o.ndt_step_m << " m, max " << o.ndt_max_iterations
      << " iterations, epsilon " << o.ndt_epsilon;
    return std::make_unique<PclOdometry<pcl::PointXYZ, decltype(reg)::element_type>>(name, describe(o, p.str()), reg,
                                                                                     xyz);
  }
  throw unknownMethod(name);
}

BaselineParams parseBaselineParams(const std::string& name) {
  if (name == "shared") return BaselineParams::kShared;
  if (name == "tuned") return BaselineParams::kTuned;
  throw pcl_pwclo::Error(
      "--baseline-params '" + name +
      "': choose shared (one set for every method) or tuned (one set per method, tuned on validation data)");
}

// The tuned sets: scripts/tune-baselines.sh (short grid, a coordinate descent), run 2026-12-17 on
// the 2-core dev machine, on validation sequences only: pwclo_synth urban seed 701, country 702,
// highway 703 (30 frames each, moving objects; seeds used nowhere else), identity guess, KITTI
// metric on 10/20/30 m segments every 5 frames. Rule: a configuration with t_rel > 20 % on any of
// them has lost the track and is out; then the lowest mean over the sequences of t_rel / best
// t_rel + r_rel / best r_rel; ties (0.02) to the faster. Every configuration tried (19, over two
// passes of the script, the second starting from the first's results):
// docs/benchmarks/tune.csv; docs/benchmarks.md, "Tuned baselines". What the short grid does not
// cover (iterations, epsilons) stays at the shared value (BaselineOptions' defaults).
BaselineOptions tunedBaselineOptions(const std::string& method) {
  BaselineOptions o;
  if (method == "icp") {
    o.max_correspondence_m = 3.0;
    o.voxel_m = 0.4;
  } else if (method == "icp_plane") {
    o.max_correspondence_m = 1.0;
    o.voxel_m = 0.4;
  } else if (method == "gicp") {
    o.max_correspondence_m = 2.0;
    o.voxel_m = 0.25;
  } else if (method == "ndt") {
    o.ndt_resolution_m = 3.0;
    o.voxel_m = 0.5;
    o.ndt_step_m = 0.3;
  } else {
    throw unknownMethod(method);
  }
  return o;
}

BaselineOptions baselineOptions(const std::string& method, BaselineParams params) {
  if (params == BaselineParams::kTuned) return tunedBaselineOptions(method);
  if (std::find(baselineNames().begin(), baselineNames().end(), method) == baselineNames().end())
    throw unknownMethod(method);
  return BaselineOptions{};
}

}  // namespace pcl_pwclo
