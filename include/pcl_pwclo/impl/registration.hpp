// Template implementation of PWCLORegistration (include it for point types other than those
// compiled into libpcl_pwclo: PointXYZ, PointXYZI, PointNormal, PointXYZRGB).
#pragma once

#include <pcl/common/io.h>
#include <pcl/common/transforms.h>
#include <pcl/point_traits.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "pcl_pwclo/impl/input_points.hpp"
#include "pcl_pwclo/registration.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {

template <typename PointSource, typename PointTarget, typename Scalar>
PWCLORegistration<PointSource, PointTarget, Scalar>::PWCLORegistration()
    : core_(std::make_unique<RegistrationCore>()), mask_(new pcl::PointCloud<pcl::PointXYZI>) {
  reg_name_ = "PWCLORegistration";
  max_iterations_ = 1;  // network runs on the re-warped source
  level_transforms_.fill(Matrix4::Identity());
  core_->options().preprocess.num_points = 0;  // the model's N
}

template <typename PointSource, typename PointTarget, typename Scalar>
PWCLORegistration<PointSource, PointTarget, Scalar>::~PWCLORegistration() = default;

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::setInputSource(const PointCloudSourceConstPtr& cloud) {
  Base::setInputSource(cloud);
  if (input_ == cloud && cloud && !cloud->empty()) useSource(nullptr);
  refinement_.clearSource();  // prepared from input_ when a refinement first needs it
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::setInputTarget(const PointCloudTargetConstPtr& cloud) {
  Base::setInputTarget(cloud);
  if (target_ == cloud && cloud && !cloud->empty()) useTarget();
  refinement_.clearTarget();
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::useSource(const pcl::Indices* indices) {
  source_rows_ = detail::usableRows(*input_, indices, min_range_m_, "source");
  core_->setSource(detail::toScan(*input_, source_rows_));
  refinement_.clearSource();
  source_indexed_ = indices != nullptr;
  source_indices_ = indices ? *indices : pcl::Indices();
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::useTarget() {
  target_rows_ = detail::usableRows(*target_, nullptr, min_range_m_, "target");
  core_->setTarget(detail::toScan(*target_, target_rows_));
  refinement_.clearTarget();
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::setMinimumRange(double range_m) {
  if (!(range_m >= 0) || !std::isfinite(range_m)) {
    throw pcl_pwclo::Error("PWCLORegistration::setMinimumRange: the range must be >= 0 m, got " +
                           std::to_string(range_m));
  }
  min_range_m_ = range_m;
  if (input_ && !input_->empty()) {
    const pcl::Indices indices = source_indices_;
    useSource(source_indexed_ ? &indices : nullptr);
  }
  if (target_ && !target_->empty()) useTarget();
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::swapSourceAndTarget() {
  if constexpr (!std::is_same_v<PointSource, PointTarget>) {
    throw std::logic_error("PWCLORegistration::swapSourceAndTarget needs the same source and target point type");
  } else {
    PointCloudSourceConstPtr old_source = input_;
    input_ = target_;
    target_ = old_source;
    core_->swap();
    refinement_.swap();  // the refinement's downsampled clouds, trees, normals and covariances too
    std::swap(source_rows_, target_rows_);
    // The target is the whole cloud (setIndices() selects source points): an indexed source
    // becomes a target of all its usable points.
    if (source_indexed_ && target_ && !target_->empty()) useTarget();
    source_indexed_ = false;
    source_indices_.clear();
  }
  // The base class's kd-tree indexes the old target: rebuild it at the next align.
  source_cloud_updated_ = true;
  target_cloud_updated_ = true;
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::clearSource() {
  core_->clearSource();
  refinement_.clearSource();
  if (input_ && !input_->empty()) {
    const pcl::Indices indices = source_indices_;
    useSource(source_indexed_ ? &indices : nullptr);
  }
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::clearTarget() {
  core_->clearTarget();
  refinement_.clearTarget();
  if (target_ && !target_->empty()) useTarget();
  target_cloud_updated_ = true;
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::setModelPath(const std::string& path) {
  core_->options().model_path = path;
  core_->invalidate();
  core_->loadModel();
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::setDevice(const std::string& device) {
  core_->options().device = device;
  core_->invalidate();
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::setNumThreads(int threads) {
  core_->options().threads = threads;
  core_->invalidate();
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::setNumPoints(int n) {
  core_->options().preprocess.num_points = n;
  core_->invalidate();
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::setCrop(double crop_x_m, double crop_y_m) {
  core_->options().preprocess.crop_x_m = crop_x_m;
  core_->options().preprocess.crop_y_m = crop_y_m;
  core_->invalidate();
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::setGroundRemoval(bool enabled, double ground_z_m) {
  core_->options().preprocess.remove_ground = enabled;
  core_->options().preprocess.ground_z_m = ground_z_m;
  core_->invalidate();
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::setLevelGroundCut(bool enabled) {
  core_->options().preprocess.level_ground_cut = enabled;
  core_->invalidate();
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::setMountYaw(double yaw_deg) {
  checkMountYaw(yaw_deg, "PWCLORegistration::setMountYaw");
  core_->options().mount_yaw_deg = yaw_deg;
  core_->invalidate();
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::setSeed(std::uint64_t seed) {
  core_->options().seed = seed;
  core_->invalidate();
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::setRefinement(Refinement r, int max_iterations) {
  RefinementOptions o = refinement_.options();
  o.method = r;
  o.max_iterations = max_iterations;
  refinement_.setOptions(o);
}

template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::computeTransformation(PointCloudSource& output,
                                                                                const Matrix4& guess) {
  // Output aliasing an input would be overwritten while it is read (fast_gicp #133).
  if ((input_ && output.points.data() == input_->points.data() && !input_->empty()) ||
      (target_ && static_cast<const void*>(output.points.data()) == static_cast<const void*>(target_->points.data()) &&
       !target_->empty())) {
    throw std::invalid_argument(
        "PWCLORegistration::align: output must not share its buffer with the source or the target cloud");
  }
  // setIndices() (PCL's source selection): the network and the refinement see those points only.
  const pcl::Indices* indices = !fake_indices_ && indices_ ? indices_.get() : nullptr;
  if ((indices != nullptr) != source_indexed_ || (indices && *indices != source_indices_)) useSource(indices);
  detail::requireRows(source_rows_, input_->size(), indices, min_range_m_, "source");
  detail::requireRows(target_rows_, target_->size(), nullptr, min_range_m_, "target");
  // With a refinement the guess is its second start and the network sees the raw pair (registration.h).
  const bool refining = refinement_.options().method != Refinement::kNone;
  const bool prewarp = guess_prewarp_ || !refining;
  const RegistrationCore::Result r = core_->align(
      prewarp ? pcl_pwclo::SE3(guess.template cast<double>()) : pcl_pwclo::SE3::Identity(), max_iterations_);
  nr_iterations_ = r.iterations;
  converged_ = r.valid;
  ground_aligned_ = r.groundAligned();
  if (core_->options().ground_alignment && !ground_aligned_) {
    const char* which = r.source_ground.fitted   ? "target cloud"
                        : r.target_ground.fitted ? "source cloud"
                                                 : "source and target clouds";
    const pcl_pwclo::GroundPlane& refused = r.source_ground.fitted ? r.target_ground : r.source_ground;
    PCL_WARN(
        "[pcl_pwclo::%s::computeTransformation] ground alignment: no road plane in the %s (%zu points "
        "near a plane under the ground cut, %zu needed, or tilted above %.0f deg; check setSensorHeight / "
        "setGroundRemoval); pitch, roll and height are the network's\n",
        reg_name_.c_str(), which, refused.inliers, pcl_pwclo::kGroundMinInliers, pcl_pwclo::kGroundMaxTiltDeg);
  }
  if (!r.valid) {
    PCL_ERROR(
        "[pcl_pwclo::%s::computeTransformation] the network gave a non-finite or improper transform; "
        "returning the guess\n",
        reg_name_.c_str());
    final_transformation_ = guess;
    transformation_ = Matrix4::Identity();
  } else {
    final_transformation_ = r.final_transform.template cast<Scalar>();
    transformation_ = r.last_increment.template cast<Scalar>();
  }
  for (int l = 0; l < 4; ++l) {
    level_transforms_[l] = r.estimate.has_level[l]
                               ? Matrix4((r.estimate.level_transforms[l] * r.last_prewarp).template cast<Scalar>())
                               : Matrix4(Matrix4::Identity());
  }
  // The mask points were the pre-warped source: bring them back to the source cloud's frame.
  pcl_pwclo::Points pts = r.estimate.mask_points;
  pcl_pwclo::transformPoints(pts, pcl_pwclo::inverse(r.last_prewarp));
  mask_.reset(new pcl::PointCloud<pcl::PointXYZI>);
  mask_->resize(static_cast<std::size_t>(pts.rows()));
  for (Eigen::Index i = 0; i < pts.rows(); ++i) {
    auto& p = (*mask_)[static_cast<std::size_t>(i)];
    p.x = pts(i, 0);
    p.y = pts(i, 1);
    p.z = pts(i, 2);
    p.intensity = i < r.estimate.mask_weights.size() ? r.estimate.mask_weights[i] : 0.0f;
  }
  refinement_iterations_ = 0;
  refinement_start_ = -1;
  refinement_start_fitness_.clear();
  if (r.valid && refining) {
    // The guess-warped start: a second network run where the raw pair's estimate and the guess part.
    const pcl_pwclo::SE3 g(guess.template cast<double>());
    Matrix4 warped = Matrix4::Identity();
    bool has_warped = false;
    if (!prewarp && core_->options().guess_warped_start && pcl_pwclo::warpedStartWanted(r.final_transform, g)) {
      const RegistrationCore::Result w = core_->align(g, max_iterations_);
      nr_iterations_ += w.iterations;
      has_warped = w.valid;
      if (has_warped) warped = w.final_transform.template cast<Scalar>();
    }
    refine(guess, prewarp, has_warped ? &warped : nullptr);
  }
  // output = final * source, every other field kept.
  if constexpr (pcl::traits::has_normal_v<PointSource>) {
    pcl::transformPointCloudWithNormals(*input_, output, final_transformation_);
  } else {
    pcl::transformPointCloud(*input_, output, final_transformation_);
  }
}

// Learned plus geometric (refinement.h): from the network's estimate and the guess, mask-weighted.
template <typename PointSource, typename PointTarget, typename Scalar>
void PWCLORegistration<PointSource, PointTarget, Scalar>::refine(const Matrix4& guess, bool prewarp,
                                                                 const Matrix4* warped) {
  if (!refinement_.hasSource()) refinement_.setSource(detail::toXYZ(*input_, source_rows_));
  if (!refinement_.hasTarget()) refinement_.setTarget(detail::toXYZ(*target_, target_rows_));
  std::vector<Eigen::Matrix4f> others;
  if (!prewarp) others.push_back(guess.template cast<float>());
  if (warped) others.push_back(warped->template cast<float>());
  const MaskWeightedRefinement::Result refined =
      refinement_.refine(final_transformation_.template cast<float>(), *mask_, others);
  if (!refined.valid) {
    PCL_WARN(
        "[pcl_pwclo::%s::computeTransformation] the %s refinement gave up: %s; returning the network's "
        "estimate\n",
        reg_name_.c_str(), refinementName(refinement_.options().method).c_str(), refined.failure.c_str());
    return;
  }
  // The last increment is the refinement's correction: final = correction * network's.
  const Matrix4 network = final_transformation_;
  final_transformation_ = refined.transform.template cast<Scalar>();
  transformation_ = final_transformation_ * network.inverse();
  refinement_iterations_ = refined.iterations;
  refinement_start_ = refined.start;
  refinement_start_fitness_ = refined.start_fitness;
}

}  // namespace pcl_pwclo
