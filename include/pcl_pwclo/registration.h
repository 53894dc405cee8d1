// PWCLORegistration: PWCLO-Net (Wang et al., CVPR 2021) as a pcl::Registration, a drop-in for
// pcl::IterativeClosestPoint, GICP or NDT:
//
//   pcl_pwclo::PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;   // the shipped model
//   reg.setInputSource(scan_j);            // the new scan
//   reg.setInputTarget(scan_j_minus_1);    // the previous one
//   reg.align(aligned);                    // aligned = T * scan_j, in scan_j-1's frame
//   Eigen::Matrix4f T = reg.getFinalTransformation();
//
// The network runs in the clouds' sensor frame (x forward, y left, z up): each cloud is cropped
// (|x|, |y| < 30 m), its ground removed (z < -1.18 m, for a sensor 1.73 m above the road) and
// N = 8192 points sampled (seeded), as in the paper. Inference lives in a non-templated core
// behind a pointer: no torch header reaches here.
//
// Input: the source's points are those of setIndices() when it was called (PCL's selection; the
// target is always the whole cloud), less the non-finite ones and those nearer the sensor than
// setMinimumRange() (1 m). The network and the refinement see the same points. align()'s output
// is the whole source transformed, organized clouds keep their width, height and NaN holes.
//
// By default the network's estimate is refined by this project's mask-weighted GICP
// (refinement.h; Refinement::kNone gives the paper's network alone), from two starts: the
// network's estimate and the align() guess (the identity when none is given), and where the two
// disagree a third, the network on the source warped by the guess (setGuessWarpedStart); the
// start whose refined result fits better wins (getRefinementStart()). The network itself then runs on the
// raw pair: it is not trained on pre-warped pairs (the shipped model diverges from a
// constant-velocity pre-warp at highway speed, docs/benchmarks.md). With setGuessPrewarp(true), or
// with the refinement off, the guess G pre-warps the source before the network, as in PCL's
// registrations: the result is R * G. getFinalTransformation() is the refined result and
// getLevelTransformations() still the network's.
#pragma once

#include <pcl/memory.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/registration.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "pcl_pwclo/refinement.h"
#include "pcl_pwclo/registration_core.h"

namespace pcl_pwclo {

template <typename PointSource, typename PointTarget, typename Scalar = float>
class PWCLORegistration : public pcl::Registration<PointSource, PointTarget, Scalar> {
 public:
  using Base = pcl::Registration<PointSource, PointTarget, Scalar>;
  using typename Base::Matrix4;
  using typename Base::PointCloudSource;
  using typename Base::PointCloudSourceConstPtr;
  using typename Base::PointCloudSourcePtr;
  using typename Base::PointCloudTarget;
  using typename Base::PointCloudTargetConstPtr;
  using typename Base::PointCloudTargetPtr;
  using Ptr = pcl::shared_ptr<PWCLORegistration<PointSource, PointTarget, Scalar>>;
  using ConstPtr = pcl::shared_ptr<const PWCLORegistration<PointSource, PointTarget, Scalar>>;

  /// Uses the shipped default model (found on first use; see pcl_pwclo::defaultModelPath()).
  PWCLORegistration();
  ~PWCLORegistration() override;

  // ---- inputs (the base class rejects empty clouds with PCL_ERROR) ----------------------------
  void setInputSource(const PointCloudSourceConstPtr& cloud) override;
  void setInputTarget(const PointCloudTargetConstPtr& cloud) override;
  /// Exchanges source and target with their cached pyramids: in scan-to-scan odometry each scan is
  /// encoded once (setInputSource(new); align(); swapSourceAndTarget();). Marks the base class's
  /// search tree stale so that getFitnessScore() stays right. Needs PointSource == PointTarget.
  void swapSourceAndTarget();
  /// Forget the cached pyramid of the source / target (a cloud changed in place keeps the pointer).
  void clearSource();
  void clearTarget();

  // ---- options (paper defaults) ----------------------------------------------------------------
  /// Points nearer the sensor (the cloud frame's origin) than this are not registered (default
  /// kDefaultMinimumRangeM; 0 keeps every finite point): the (0, 0, 0) that Ouster-style drivers
  /// write for each beam without a return, and returns from the vehicle or the hand carrying the
  /// sensor. Non-finite points (organized clouds' NaN holes) are never registered; align()'s
  /// output is still every input point transformed, in the input's shape. Throws pcl_pwclo::Error
  /// for a negative or non-finite range; align() throws one naming the cloud that keeps no point.
  static constexpr double kDefaultMinimumRangeM = 1.0;
  void setMinimumRange(double range_m);
  double getMinimumRange() const { return min_range_m_; }
  /// A model file (written by pwclo_train or pwclo_model). Loaded at once: throws pcl_pwclo::Error
  /// naming the path when it is missing, truncated or not a model.
  void setModelPath(const std::string& path);
  const std::string& getModelPath() const { return core_->options().model_path; }
  /// "cpu" (default), "cuda" or "cuda:N"; a CUDA request on a build without CUDA throws at the next load.
  void setDevice(const std::string& device);
  const std::string& getDevice() const { return core_->options().device; }
  /// libtorch intra-op threads, applied when the model is loaded (process-wide; 0 = leave as is).
  void setNumThreads(int threads);
  /// Points fed to the network per cloud (0, the default: the model's N, 8192 for the paper's).
  void setNumPoints(int n);
  /// Keep |x| < crop_x_m and |y| < crop_y_m (sensor frame). Default 30 m, 30 m.
  void setCrop(double crop_x_m, double crop_y_m);
  /// Drop points with z < ground_z_m (default -1.18 m); `enabled = false` keeps the ground.
  void setGroundRemoval(bool enabled, double ground_z_m = -1.18);
  /// The ground removal for a sensor mounted `height_m` above the road: drop what lies less than
  /// 0.55 m above the road, as the default does for KITTI's HDL-64E at 1.73 m (z < 0.55 - height_m;
  /// pwclo_synth --mount-height). Throws pcl_pwclo::Error unless 0 < height_m <= 10.
  void setSensorHeight(double height_m) { setGroundRemoval(true, groundCutForSensorHeight(height_m)); }
  /// Level ground cut (default off; not in the paper): tilt the ground-removal plane parallel to the
  /// road plane fitted to each cloud (PreprocessOptions::level_ground_cut; docs/network.md, "Level
  /// ground cut").
  void setLevelGroundCut(bool enabled);
  /// Whether the cut is applied: set here, or recorded in the model (a model trained with the cut
  /// is always run with it; pcl_pwclo::nn::ModelConfig::level_ground_cut). Loads the model.
  bool getLevelGroundCut() const { return core_->levelGroundCutInEffect(); }
  /// Pitch, roll and height from the road (default off; not in the paper): turn the final
  /// transform by the smallest rotation that brings the source's fitted road normal onto the
  /// target's and set its translation along that normal from the two roads' heights
  /// (RegistrationOptions::ground_alignment, pcl_pwclo::alignToGround; docs/network.md, "Pitch, roll
  /// and height from the road"). The network's yaw and translation along the road are kept.
  void setGroundAlignment(bool enabled) { core_->options().ground_alignment = enabled; }
  bool getGroundAlignment() const { return core_->options().ground_alignment; }
  /// Whether the last align() took pitch, roll and height from the road: the option on and a road
  /// plane fitted in both clouds. When a fit is refused (fewer than pcl_pwclo::kGroundMinInliers road
  /// points, or tilted above pcl_pwclo::kGroundMaxTiltDeg) a PCL_WARN says so and the network's
  /// estimate stands.
  bool getGroundAligned() const { return ground_aligned_; }
  /// Seed of the point sampling (default 1): the same seed gives the same result.
  void setSeed(std::uint64_t seed);
  const RegistrationOptions& getOptions() const { return core_->options(); }
  /// Mirror averaging (default off; not in the paper): also register the pair mirrored across the
  /// sensor's x-z plane (y -> -y) and take the midpoint of the two estimates, which cancels the
  /// part of the network's error that is not mirror-symmetric (a drift of yaw and roll); the
  /// network's time doubles. Measured with the N = 4096 fine-tune: better on validation, worse in
  /// r_rel on most held-out sequences (a pitch bias does not mirror): not recommended
  /// (docs/network.md, "Mirror averaging"). `part` = MirrorPart::kRotation averages the rotation
  /// only and keeps the direct run's translation: with setGroundAlignment(true) it lowers the mean
  /// held-out rotation error, not on every route (docs/model-card.md, "Mirror-averaged
  /// rotation"). The caches are kept.
  void setMirrorAveraging(bool enabled, MirrorPart part = MirrorPart::kPose) {
    core_->options().mirror_average = enabled;
    core_->options().mirror_part = part;
  }
  bool getMirrorAveraging() const { return core_->options().mirror_average; }
  MirrorPart getMirrorPart() const { return core_->options().mirror_part; }
  /// The geometric refinement after the network (refinement.h): Refinement::kGICP (the default),
  /// kVoxelGICP (faster), kPointToPlane, kPclGICP or kNone (the paper's network alone), with at most
  /// `max_iterations` (>= 1) iterations a pass; the other settings keep their values
  /// (RefinementOptions' defaults at first). Throws pcl_pwclo::Error for max_iterations < 1.
  void setRefinement(Refinement r, int max_iterations = RefinementOptions().max_iterations);
  /// Every setting of the refinement at once (validated: pcl_pwclo::Error naming a bad value).
  void setRefinementOptions(const RefinementOptions& o) { refinement_.setOptions(o); }
  const RefinementOptions& getRefinementOptions() const { return refinement_.options(); }
  /// Whether align()'s guess pre-warps the network's source (final = R * G) even with a refinement
  /// (default false: the network registers the raw pair and the guess is the refinement's second
  /// start). Without a refinement the guess always pre-warps.
  void setGuessPrewarp(bool enabled) { guess_prewarp_ = enabled; }
  bool getGuessPrewarp() const { return guess_prewarp_; }
  /// Whether, with a refinement and a guess the network's estimate disagrees with (farther apart
  /// than kWarpedStartTranslationM / kWarpedStartRotationDeg: warpedStartWanted), the network also
  /// registers the source warped by the guess, its answer a third start of the refinement (default
  /// true). It is the safeguard for motions beyond the network's training (keyframes metres apart:
  /// the raw pair's estimate falls short, the guess is near but outside the refinement's basin);
  /// it costs one more network run on the pairs where it runs, none elsewhere
  /// (docs/design.md, "The guess-warped start").
  /// The sensor's mount yaw in degrees (RegistrationOptions::mount_yaw_deg; default 0): its x axis
  /// turned this much about z, counter-clockwise seen from above, from the direction of travel (90:
  /// x to the left, 180: backwards). The network, trained with x forward, sees both clouds turned
  /// into the travel frame; the results are in the sensor frame as always. Throws pcl_pwclo::Error
  /// outside [-360, 360]. Clears the caches.
  void setMountYaw(double yaw_deg);
  double getMountYaw() const { return core_->options().mount_yaw_deg; }
  void setGuessWarpedStart(bool enabled) { core_->options().guess_warped_start = enabled; }
  bool getGuessWarpedStart() const { return core_->options().guess_warped_start; }

  // ---- results beyond PCL's --------------------------------------------------------------------
  /// Per output level l = 0 (final) .. 3 (coarse, 64 points), the last run's estimates composed with
  /// its pre-warp, like getFinalTransformation(); levels the model does not have are identity.
  std::array<Matrix4, 4> getLevelTransformations() const { return level_transforms_; }
  /// The last run's embedding mask (Eqs. 6-11): the sampled source points of the output level in
  /// the source cloud's frame, with one weight each in `intensity` (softmax over points, mean over
  /// channels: higher = trusted more; moving objects get low weights).
  pcl::PointCloud<pcl::PointXYZI>::Ptr getEmbeddingMask() const { return mask_; }
  /// Network runs of the last align (setMaximumIterations; default 1; twice that where the
  /// guess-warped start ran).
  int getNumIterations() const { return nr_iterations_; }
  /// ICP / GICP iterations of the last align's refinement (0 without one, or when it gave up:
  /// then the network's estimate is the result and a PCL_WARN says so).
  int getRefinementIterations() const { return refinement_iterations_; }
  /// Which start the last align's refinement kept: 0 the network's estimate, 1 the guess, 2 the
  /// network's estimate from the guess-warped source (setGuessWarpedStart); -1 without a refinement
  /// (or when it gave up).
  int getRefinementStart() const { return refinement_start_; }
  /// The truncated fitness of each start after refining (index as getRefinementStart(); m^2, lower
  /// is better, infinity where a start did not converge to a valid result or was the same as an
  /// earlier one); empty without a refinement. Three entries when the guess-warped start ran.
  const std::vector<double>& getRefinementStartFitness() const { return refinement_start_fitness_; }
  /// Clouds the refinement downsampled since construction (its caches at work; for tests).
  std::size_t getRefinementPrepareCount() const { return refinement_.prepareCount(); }
  /// Clouds encoded since construction (the caches at work; for tests and benchmarks).
  std::size_t getEncodeCount() const { return core_->encodeCount(); }

  PCL_MAKE_ALIGNED_OPERATOR_NEW

 protected:
  void computeTransformation(PointCloudSource& output, const Matrix4& guess) override;

  using Base::converged_;
  using Base::fake_indices_;
  using Base::final_transformation_;
  using Base::indices_;
  using Base::input_;
  using Base::max_iterations_;
  using Base::nr_iterations_;
  using Base::reg_name_;
  using Base::source_cloud_updated_;
  using Base::target_;
  using Base::target_cloud_updated_;
  using Base::transformation_;

 private:
  /// The usable rows of input_ (of `indices` when given: setIndices()) to the network and the refinement.
  void useSource(const pcl::Indices* indices);
  void useTarget();
  /// The refinement of the network's estimate (final_transformation_) from it and, unless
  /// `prewarp`, from `guess` and the network's estimate from the guess-warped source (`warped`,
  /// when it ran); on success final_transformation_ is its result.
  void refine(const Matrix4& guess, bool prewarp, const Matrix4* warped);

  std::unique_ptr<RegistrationCore> core_;
  double min_range_m_ = kDefaultMinimumRangeM;
  std::vector<int> source_rows_, target_rows_;  // the rows of input_ / target_ registered
  bool source_indexed_ = false;                 // source_rows_ were taken from source_indices_
  pcl::Indices source_indices_;
  std::array<Matrix4, 4> level_transforms_;
  pcl::PointCloud<pcl::PointXYZI>::Ptr mask_;
  MaskWeightedRefinement refinement_;
  int refinement_iterations_ = 0;
  int refinement_start_ = -1;
  std::vector<double> refinement_start_fitness_;
  bool guess_prewarp_ = false;
  bool ground_aligned_ = false;
};

}  // namespace pcl_pwclo

#if !defined(PWCLO_NO_PRECOMPILE) && !defined(PWCLO_REGISTRATION_CPP_)
// The common point types are compiled into libpcl_pwclo; others include impl/registration.hpp.
// Mixed source/target types are not offered: PCL 1.13's own Registration<A, B> base does not
// compile for A != B when align() is used (PCL #5727).
extern template class pcl_pwclo::PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ>;
extern template class pcl_pwclo::PWCLORegistration<pcl::PointXYZI, pcl::PointXYZI>;
extern template class pcl_pwclo::PWCLORegistration<pcl::PointNormal, pcl::PointNormal>;
extern template class pcl_pwclo::PWCLORegistration<pcl::PointXYZRGB, pcl::PointXYZRGB>;
#else
#include "pcl_pwclo/impl/registration.hpp"
#endif
