// The PWCLO-Net inference core behind a pointer (PIMPL): no torch header reaches its users (the
// PCL adapter, the tools). Encode a sampled scan once, reuse it as source of one pair and target
// of the next (scan-to-scan odometry). Frames (docs/design.md, "Frames and conventions"): the
// estimate T maps the source (PC1, scan j) into the target's frame (PC2, scan j-1), the paper's
// warp p' = q p q^-1 + t.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pcl_pwclo/dataset/scan.h"
#include "pcl_pwclo/nn/config.h"  // plain types only, no torch
#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo {

/// Where and how the network runs.
struct EstimatorOptions {
  std::string device = "cpu";  ///< "cpu" or "cuda" / "cuda:N" (pcl_pwclo::Error when unavailable)
  int threads = 0;             ///< > 0: torch::set_num_threads(threads) (process-wide); 0: leave as is
  std::uint64_t seed = 0;      ///< torch seed for randomInit (weights) and nothing else at inference
  bool tune_allocator = true;  ///< call tuneAllocatorForInference() (process-wide; see there)
};

/// libtorch's intra-op thread count (torch::get_num_threads; process-wide).
int inferenceThreads();
/// Sets it (torch::set_num_threads; process-wide, every estimator and any other torch user of the
/// process). pcl_pwclo never calls it on its own: only for EstimatorOptions::threads > 0 (at each
/// PoseEstimator construction) and PWCLORegistration::setNumThreads(n > 0) (at each model load,
/// cached model or not). Throws pcl_pwclo::Error for threads < 1.
void setInferenceThreads(int threads);

/// Makes glibc keep freed large blocks (up to 32 MB) in the heap instead of unmapping them, so
/// the network's per-layer buffers are not page-faulted in afresh on every forward: 2-4x faster
/// CPU inference with a libtorch that has no caching CPU allocator (Debian's). Process-wide
/// (mallopt); a no-op off glibc. Idempotent.
void tuneAllocatorForInference();

/// A scan's feature pyramid (xyz + features per level), computed once by PoseEstimator::encode.
/// Cheap to copy (shared, immutable); usable only with the estimator that made it.
class EncodedCloud {
 public:
  EncodedCloud() = default;
  bool empty() const { return !data_; }
  /// The sampled input points the pyramid was built from.
  const Points& points() const;

  struct Data;  // defined in the implementation (holds torch tensors)

 private:
  friend class PoseEstimator;
  std::shared_ptr<const Data> data_;
};

/// One pair's estimate.
struct PoseEstimate {
  SE3 transform = SE3::Identity();  ///< T: source -> target (the output level l0); all NaN when
                                    ///< the network's output was non-finite (degenerate input)
  /// Per level l = 0 (output) .. 3 (coarse); levels without a pose (no warp-refinement) are the
  /// identity and `has_level[l]` is false.
  std::array<SE3, 4> level_transforms{SE3::Identity(), SE3::Identity(), SE3::Identity(), SE3::Identity()};
  std::array<bool, 4> has_level{false, false, false, false};
  Quat q = quatIdentity();       ///< the network's raw output quaternion [w, x, y, z]
  Vec3 t = Vec3::Zero();         ///< and translation
  Points mask_points;            ///< the source's output-level sampled points (l0), sensor frame
  Eigen::VectorXf mask_weights;  ///< per mask point: softmax-over-points mask weight, mean over
                                 ///< channels (sums to 1; uniform without a mask)
};

/// encode() and estimate() are const and keep no per-call state, so one estimator may serve
/// several threads (torch's intra-op threads are shared process-wide).
class PoseEstimator {
 public:
  /// Loads a weight file written by save() or `pwclo_model --out`; throws pcl_pwclo::Error naming
  /// the path and the problem (not a model file, truncated, other version/config, bad shapes).
  explicit PoseEstimator(const std::string& model_path, const EstimatorOptions& options = {});
  /// A randomly initialised network (Xavier-uniform, zero biases) from options.seed.
  static PoseEstimator randomInit(const nn::ModelConfig& config = {}, const EstimatorOptions& options = {});
  ~PoseEstimator();
  PoseEstimator(PoseEstimator&&) noexcept;
  PoseEstimator& operator=(PoseEstimator&&) noexcept;

  /// The pyramid of one sampled scan: exactly numPoints() rows (preprocess.h samples them).
  EncodedCloud encode(const Points& sampled_points) const;
  /// T mapping source (PC1) into target (PC2). Deterministic (eval mode, no dropout).
  PoseEstimate estimate(const EncodedCloud& source, const EncodedCloud& target) const;
  /// encode both, then estimate.
  PoseEstimate estimate(const Points& source, const Points& target) const;

  /// N, the points per input scan.
  int numPoints() const;
  const nn::ModelConfig& config() const;
  std::string device() const;
  /// Trainable parameters, total and per module ("set_conv_l0", ..., "refine_l0.mask", "loss").
  std::int64_t numParameters() const;
  std::vector<std::pair<std::string, std::int64_t>> parameterCounts() const;
  /// Writes the weight file (atomic).
  void save(const std::string& path) const;
  /// The same weights at N = `num_points` (nn::ModelConfig::withNumPoints: every level's points
  /// scaled, the neighbour counts capped), on this estimator's device. Throws pcl_pwclo::Error for an N
  /// out of range or a config that is not a standard scaling.
  PoseEstimator withNumPoints(int num_points, const EstimatorOptions& options = {}) const;

  struct Impl;

 private:
  explicit PoseEstimator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace pcl_pwclo
