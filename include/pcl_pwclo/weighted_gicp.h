// WeightedGICP: this project's geometric registration (geometric/weighted_alignment.h) as a plain
// pcl::Registration, for use without the network, like pcl::GeneralizedIterativeClosestPoint:
//
//   pcl_pwclo::WeightedGICP<pcl::PointXYZ, pcl::PointXYZ> reg;   // voxelised GICP
//   reg.setInputSource(scan_j);
//   reg.setInputTarget(scan_j_minus_1);
//   reg.align(aligned, guess);
//   Eigen::Matrix4f T = reg.getFinalTransformation();
//
// Residuals: voxelised GICP (default), GICP or point-to-plane; per-point source weights
// (setSourceWeights: each residual's squared cost times its point's weight); a Geman-McClure
// kernel with an adaptive scale; an optional degeneracy-aware step; threads for the sums.
// PCL's options mean what they mean in PCL: setMaxCorrespondenceDistance (GICP, point-to-plane:
// the pairing distance; voxelised GICP: the voxels' edge), setMaximumIterations,
// setTransformationEpsilon (translation, m) and setTransformationRotationEpsilon (as a rotation
// angle's cosine, PCL's convention). getFitnessScore() is PCL's (mean squared nearest-neighbour
// distance of the aligned source); hasConverged() is false when too few pairs were found.
// Each cloud is prepared once (downsampled, KD-tree, covariances) and kept across
// swapSourceAndTarget().
#pragma once

#include <pcl/common/transforms.h>
#include <pcl/point_cloud.h>
#include <pcl/registration/registration.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "pcl_pwclo/geometric/scan_geometry.h"
#include "pcl_pwclo/geometric/voxel_downsample.h"  // kNoVoxel
#include "pcl_pwclo/geometric/weighted_alignment.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {

template <typename PointSource, typename PointTarget, typename Scalar = float>
class WeightedGICP : public pcl::Registration<PointSource, PointTarget, Scalar> {
 public:
  using Base = pcl::Registration<PointSource, PointTarget, Scalar>;
  using typename Base::Matrix4;
  using typename Base::PointCloudSource;
  using typename Base::PointCloudSourceConstPtr;
  using typename Base::PointCloudTargetConstPtr;
  using Ptr = pcl::shared_ptr<WeightedGICP>;
  using Residual = pcl_pwclo::geometric::Residual;

  WeightedGICP() {
    reg_name_ = "WeightedGICP";
    max_iterations_ = 30;
    corr_dist_threshold_ = 1.0;
    transformation_epsilon_ = 1e-4;
    transformation_rotation_epsilon_ = std::cos(1e-5);
  }

  void setInputSource(const PointCloudSourceConstPtr& cloud) override {
    Base::setInputSource(cloud);
    source_.reset();
    weights_.clear();
  }
  void setInputTarget(const PointCloudTargetConstPtr& cloud) override {
    Base::setInputTarget(cloud);
    target_geometry_.reset();
  }
  /// Exchanges source and target with what was prepared for them (the weights are dropped).
  void swapSourceAndTarget() {
    static_assert(std::is_same_v<PointSource, PointTarget>, "swapSourceAndTarget needs one point type");
    std::swap(input_, target_);
    std::swap(source_, target_geometry_);
    weights_.clear();
    source_cloud_updated_ = target_cloud_updated_ = true;
  }

  void setResidual(Residual r) { residual_ = r; }
  Residual getResidual() const { return residual_; }
  /// Voxel downsampling of both clouds (> 0 m; default 0.25) and the covariances' neighbours
  /// (>= 3; default 10); a change drops the prepared clouds. Throws pcl_pwclo::Error for a bad value.
  void setVoxelSize(double voxel_m) { setGeometry({voxel_m, geometry_.neighbours, geometry_.covariance_cell_m}); }
  double getVoxelSize() const { return geometry_.voxel_m; }
  void setNeighbours(int k) { setGeometry({geometry_.voxel_m, k, geometry_.covariance_cell_m}); }
  int getNeighbours() const { return geometry_.neighbours; }
  /// > 0: one covariance per cell of this edge, shared by its points (faster; the refinement of
  /// PWCLORegistration uses 0.75 m); 0 (default): each point's own neighbours. Drops the prepared clouds.
  void setCovarianceCell(double cell_m) { setGeometry({geometry_.voxel_m, geometry_.neighbours, cell_m}); }
  double getCovarianceCell() const { return geometry_.covariance_cell_m; }
  /// Keep the pairs after an iteration that moves a point 20 m out by less than this (m; the
  /// refinement of PWCLORegistration uses 0.01); 0 (default): search every iteration.
  void setCorrespondenceReuse(double motion_m) {
    pcl_pwclo::geometric::AlignmentOptions o;
    o.reuse_motion_m = motion_m;
    pcl_pwclo::geometric::validate(o);  // pcl_pwclo::Error naming a negative or non-finite value
    reuse_motion_m_ = motion_m;
  }
  void setRobustKernel(pcl_pwclo::geometric::RobustKernel k) { kernel_ = k; }
  void setDegeneracyRatio(double ratio) { degeneracy_ratio_ = ratio; }
  void setNumThreads(int threads) { threads_ = threads; }
  /// One weight in [0, 1] per point of the source cloud set last (the mean of its points' weights
  /// goes to each downsampled point); empty: all 1. Throws pcl_pwclo::Error for a count that does not match.
  void setSourceWeights(std::vector<float> weights) {
    if (!weights.empty() && (!input_ || weights.size() != input_->size())) {
      throw pcl_pwclo::Error("WeightedGICP::setSourceWeights: " + std::to_string(weights.size()) +
                             " weights for a source of " + std::to_string(input_ ? input_->size() : 0) +
                             " points; set the source first and give one weight per point");
    }
    weights_ = std::move(weights);
  }
  /// Gauss-Newton iterations of the last align.
  int getNumIterations() const { return nr_iterations_; }
  /// Clouds prepared since construction (the caches at work; for tests).
  std::size_t getPrepareCount() const { return prepare_count_; }

 protected:
  void computeTransformation(PointCloudSource& output, const Matrix4& guess) override {
    pcl_pwclo::geometric::AlignmentOptions o;
    o.residual = residual_;
    o.max_iterations = max_iterations_;
    o.max_correspondence_m = corr_dist_threshold_;
    o.voxel_m = corr_dist_threshold_;
    o.kernel = kernel_;
    o.degeneracy_ratio = degeneracy_ratio_;
    o.epsilon_translation_m = transformation_epsilon_;
    o.epsilon_rotation_rad = transformation_rotation_epsilon_ > 0 && transformation_rotation_epsilon_ <= 1
                                 ? std::acos(transformation_rotation_epsilon_)
                                 : 0.0;
    o.threads = threads_;
    o.reuse_motion_m = reuse_motion_m_;
    if (!source_) source_ = prepare(*input_);
    if (!target_geometry_) target_geometry_ = prepare(*target_);
    const pcl_pwclo::geometric::AlignmentResult r = pcl_pwclo::geometric::alignScans(
        source_->geometry, target_geometry_->geometry, downsampledWeights(), guess.template cast<double>(), o);
    nr_iterations_ = r.iterations;
    converged_ = r.valid;
    final_transformation_ = r.valid ? Matrix4(r.transform.template cast<Scalar>()) : guess;
    transformation_ = final_transformation_;
    pcl::transformPointCloud(*input_, output, final_transformation_);
  }

  using Base::converged_;
  using Base::corr_dist_threshold_;
  using Base::final_transformation_;
  using Base::input_;
  using Base::max_iterations_;
  using Base::nr_iterations_;
  using Base::reg_name_;
  using Base::source_cloud_updated_;
  using Base::target_;
  using Base::target_cloud_updated_;
  using Base::transformation_;
  using Base::transformation_epsilon_;
  using Base::transformation_rotation_epsilon_;

 private:
  /// One cloud prepared, with each of its points' row in the downsampled cloud (for the weights).
  struct Prepared {
    std::vector<std::uint32_t> voxel_of;
    pcl_pwclo::geometric::ScanGeometry geometry;
  };
  using Geometry = std::shared_ptr<const Prepared>;

  template <typename PointT>
  Geometry prepare(const pcl::PointCloud<PointT>& cloud) {
    pcl_pwclo::Points pts(Eigen::Index(cloud.size()), 3);
    for (std::size_t i = 0; i < cloud.size(); ++i) pts.row(Eigen::Index(i)) << cloud[i].x, cloud[i].y, cloud[i].z;
    ++prepare_count_;
    std::vector<std::uint32_t> voxel_of;
    pcl_pwclo::geometric::ScanGeometry geometry(pts, geometry_, &voxel_of);
    return std::make_shared<const Prepared>(Prepared{std::move(voxel_of), std::move(geometry)});
  }
  /// The mean of each downsampled source point's input weights (empty: all 1).
  std::vector<float> downsampledWeights() const {
    if (weights_.empty()) return {};
    const std::vector<std::uint32_t>& voxel_of = source_->voxel_of;
    const std::size_t n = source_->geometry.size();
    std::vector<double> sum(n, 0.0), count(n, 0.0);
    for (std::size_t i = 0; i < voxel_of.size(); ++i) {
      if (voxel_of[i] == pcl_pwclo::geometric::kNoVoxel) continue;
      sum[voxel_of[i]] += double(std::clamp(weights_[i], 0.0f, 1.0f));
      count[voxel_of[i]] += 1.0;
    }
    std::vector<float> w(n, 1.0f);
    for (std::size_t v = 0; v < n; ++v) w[v] = count[v] > 0 ? float(sum[v] / count[v]) : 1.0f;
    return w;
  }
  void setGeometry(const pcl_pwclo::geometric::GeometryOptions& g) {
    pcl_pwclo::geometric::validate(g);
    geometry_ = g;
    source_.reset();
    target_geometry_.reset();
  }

  Residual residual_ = Residual::kVoxelGICP;
  pcl_pwclo::geometric::GeometryOptions geometry_;
  pcl_pwclo::geometric::RobustKernel kernel_ = pcl_pwclo::geometric::RobustKernel::kGemanMcClure;
  double degeneracy_ratio_ = 0.0;
  double reuse_motion_m_ = 0.0;
  int threads_ = 1;
  std::vector<float> weights_;
  Geometry source_, target_geometry_;  // target_ is the base class's target cloud
  std::size_t prepare_count_ = 0;
};

}  // namespace pcl_pwclo
