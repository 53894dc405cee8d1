// Learned plus geometric: PCL's point-to-plane ICP or GICP after the network, a coarse pass then a
// precise one (RefinementOptions), started from its estimate, with each source point weighted by
// the network's embedding mask (paper Sec. 3.4, Eqs. 6-11: the mask's weights are low on points
// that do not fit the rigid motion, moving objects above all, so those points pull less here too).
//
// Built from PCL's parts: pcl::VoxelGrid, pcl::NormalEstimation, pcl::search::KdTree,
// pcl::registration::CorrespondenceEstimation with TransformationEstimationPointToPlaneLLSWeighted
// (point-to-plane), pcl::GeneralizedIterativeClosestPoint with caller-given covariances (GICP).
// Each cloud's structures (downsampled points, search tree, normals or covariances) are computed
// once, when first needed, and travel with the cloud through swap(): in scan-to-scan odometry
// every scan is prepared once.
//
// The mask's weights reach the refinement by this rule (mask_radius_m, maskWeights()): a source
// point takes the weight w of its nearest mask point, as M * w (M mask points: 1 is the uniform
// weight of a softmax over points) capped at 1, so that points the network trusts at least
// uniformly count fully and the others in proportion; a point with no mask point within
// mask_radius_m (the ground and the far field, which the network's crop and ground removal drop)
// counts fully. Point-to-plane weights each squared residual by it; GICP divides the point's
// source covariance by it (a low weight spreads the point's distribution, so its Mahalanobis term
// shrinks; PCL's GICP takes covariances, not weights).
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace pcl_pwclo {

enum class Refinement {
  kNone,          ///< the paper's network alone (the default)
  kPointToPlane,  ///< point-to-plane ICP, mask-weighted residuals
  kGICP,          ///< generalized ICP, mask-scaled source covariances
};

/// "none", "point-to-plane", "gicp".
std::string refinementName(Refinement r);
/// The inverse of refinementName; throws pwclo::Error naming the value and the choices.
Refinement parseRefinement(const std::string& name);

struct RefinementOptions {
  Refinement method = Refinement::kNone;
  // The defaults are the set tuned on validation data (scripts/tune-baselines.sh --refinement;
  // docs/benchmarks.md, "Tuning the refinement"): GICP's numbers; 50 iterations a pass, a coarse
  // pass with 1 m pairs, then 0.5 m; 0.25 m voxels; covariances of 10 neighbours.
  int max_iterations = 50;            ///< ICP / GICP iterations at most, per pass (>= 1)
  double voxel_m = 0.25;              ///< voxel grid of both clouds (the baselines' setting)
  double max_correspondence_m = 0.5;  ///< pairs farther apart are not used
  /// Coarse to fine (0 or <= max_correspondence_m: one pass): when larger, a first pass of at most
  /// max_iterations with pairs up to this distance (a wide basin for a network estimate that is
  /// far off), then the pass with max_correspondence_m from its result (the precise one). The first
  /// pass's answer stands when the second is not valid; the network's when neither is.
  double coarse_max_correspondence_m = 1.0;
  int neighbours = 10;                  ///< k of the normals / covariances (PCL GICP's default: 20)
  double epsilon_translation_m = 1e-4;  ///< stop when an iteration moves less than this ...
  double epsilon_rotation_rad = 1e-5;   ///< ... and turns less than this
  double mask_radius_m = 1.0;           ///< see the header comment: farther from every mask point, weight 1
};

/// Throws pwclo::Error naming the option when one is out of range.
void validate(const RefinementOptions& o);

class MaskWeightedRefinement {
 public:
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  using Mask = pcl::PointCloud<pcl::PointXYZI>;

  MaskWeightedRefinement();
  ~MaskWeightedRefinement();

  /// Sets the options (validated); a change of voxel or neighbours drops the prepared clouds.
  void setOptions(const RefinementOptions& o);
  const RefinementOptions& options() const { return options_; }

  /// The clouds, raw (finite points are kept; nothing is computed until refine()).
  void setSource(Cloud::ConstPtr raw);
  void setTarget(Cloud::ConstPtr raw);
  bool hasSource() const;
  bool hasTarget() const;
  void clearSource();
  void clearTarget();
  /// Exchanges source and target with everything prepared for them.
  void swap();

  struct Result {
    Eigen::Matrix4f transform = Eigen::Matrix4f::Identity();  ///< maps the raw source into the target
    int iterations = 0;
    bool valid = false;               ///< finite, and enough correspondences every iteration
    std::size_t correspondences = 0;  ///< pairs used in the last iteration
  };
  /// Refines `initial` (source -> target) with options().method (kNone returns `initial`), the
  /// source points weighted by `mask` (points in the source's frame, weights in intensity; an
  /// empty mask weighs every point 1). Throws pwclo::Error when a cloud is missing.
  Result refine(const Eigen::Matrix4f& initial, const Mask& mask);

  /// The downsampled source (prepared on demand) and its weights from `mask` by the rule above.
  const Cloud& sourcePoints();
  std::vector<float> maskWeights(const Mask& mask);
  /// Clouds prepared (downsampled) since construction; for the caching tests.
  std::size_t prepareCount() const { return prepare_count_; }

 private:
  struct Prepared;
  Prepared& prepared(std::unique_ptr<Prepared>& slot, const char* which);
  /// One pass of options().method with pairs up to max_correspondence_m.
  Result pass(const Eigen::Matrix4f& initial, double max_correspondence_m, Prepared& src, Prepared& tgt,
              const std::vector<float>& w);
  Result pointToPlane(const Eigen::Matrix4f& initial, double max_correspondence_m, Prepared& src, Prepared& tgt,
                      const std::vector<float>& w);
  Result gicp(const Eigen::Matrix4f& initial, double max_correspondence_m, Prepared& src, Prepared& tgt,
              const std::vector<float>& w);

  RefinementOptions options_;
  std::unique_ptr<Prepared> source_, target_;
  std::size_t prepare_count_ = 0;
};

}  // namespace pcl_pwclo
