// Learned plus geometric: this project's own registration (geometric/weighted_alignment.h:
// GICP (the default), voxelised GICP or point-to-plane, Gauss-Newton on SE(3) with a robust kernel) after the
// network, with each source point weighted by the network's embedding mask (paper Sec. 3.4, Eqs.
// 6-11: the mask's weights are low on points that do not fit the rigid motion, moving objects above
// all, so those points pull less here too), from several starts.
//
// Each cloud is prepared once (voxel-downsampled points, KD-tree, covariances, voxel
// distributions; geometric/scan_geometry.h), when first needed, and travels with the cloud through
// swap(): in scan-to-scan odometry every scan is prepared once.
//
// Starts: the network's estimate and any others the caller gives (the align() guess, constant
// velocity in odometry). Each goes through the coarse pass (wide pairs, every 4th source point),
// the result with the lowest truncated fitness wins (geometric::truncatedFitness over the precise
// pass's pairing distance, mask-weighted) and goes on to the precise pass: a network estimate far
// off loses to a good guess and the other way round. Result::start says which won.
//
// The mask's weights reach the residuals by this rule (mask_radius_m, maskWeights()): a source
// point takes the weight w of its nearest mask point, as M * w (M mask points: 1 is the uniform
// weight of a softmax over points) capped at 1, so that points the network trusts at least
// uniformly count fully and the others in proportion; a point with no mask point within
// mask_radius_m (the ground and the far field, which the network's crop and ground removal drop)
// counts fully. Each residual's squared cost is multiplied by its point's weight.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "pcl_pwclo/geometric/robust_kernel.h"

namespace pcl_pwclo::geometric {
class ScanGeometry;
}  // namespace pcl_pwclo::geometric

namespace pcl_pwclo {

enum class Refinement {
  kNone,          ///< the paper's network alone (a setting)
  kPointToPlane,  ///< point-to-plane (Chen and Medioni)
  kGICP,          ///< generalized ICP (Segal et al.), nearest-neighbour pairs (default)
  kVoxelGICP,     ///< voxelised GICP (Koide et al.): the target's voxel distributions, no search (faster)
  /// PCL's GICP with the source covariances divided by the mask weights (PCL's GICP takes
  /// covariances, not weights), from the same starts: the comparison this project's own is measured by
  kPclGICP,
};

/// "none", "point-to-plane", "gicp", "vgicp", "pcl-gicp".
std::string refinementName(Refinement r);
/// The inverse of refinementName; throws pcl_pwclo::Error naming the value and the choices.
Refinement parseRefinement(const std::string& name);

struct RefinementOptions {
  Refinement method = Refinement::kGICP;  ///< the default of PWCLORegistration and pwclo_odometry
  int max_iterations = 30;                ///< Gauss-Newton iterations at most, per pass (>= 1)
  double voxel_m = 0.25;                  ///< voxel downsampling of both clouds
  double max_correspondence_m = 0.35;     ///< the precise pass's pairing distance (VGICP: voxels of twice it)
  /// Coarse to fine (0 or <= max_correspondence_m: one pass): when larger, a first pass with pairs
  /// up to this distance (a wide basin for a start that is far off), then the precise pass from its
  /// result. The first pass's answer stands when the second is not valid.
  double coarse_max_correspondence_m = 1.0;
  int neighbours = 10;  ///< k of the covariances and normals
  /// > 0: one covariance per cubic cell of this edge, from the k neighbours of the cell's centroid,
  /// shared by the cell's points (geometric::estimateSharedCovariances: a search per cell instead
  /// of per point); 0: each point's own k neighbours
  double covariance_cell_m = 0.75;
  int precise_stride = 1;  ///< the precise pass uses every n-th source point (>= 1)
  /// Keep a pass's pairs after an iteration that moves a point 20 m out by less than this (>= 0;
  /// 0: search every iteration; geometric::AlignmentOptions::reuse_motion_m)
  double reuse_motion_m = 0.01;
  double epsilon_translation_m = 1e-4;  ///< stop when an iteration moves less than this ...
  double epsilon_rotation_rad = 1e-5;   ///< ... and turns less than this
  double mask_radius_m = 1.0;           ///< see the header comment: farther from every mask point, weight 1
  pcl_pwclo::geometric::RobustKernel kernel = pcl_pwclo::geometric::RobustKernel::kGemanMcClure;  ///< adaptive scale
  /// > 0: keep the update out of directions the residuals hardly constrain (weighted_alignment.h)
  double degeneracy_ratio = 0.0;
  int threads = 1;  ///< threads of the residual sums (>= 1; 1: the sequential result)
  /// Which starts are refined: all (the default), the network's estimate alone, or the others
  /// alone (the guess; the network's estimate when there are none). For measuring what each gives.
  enum class Starts { kAll, kNetwork, kOthers };
  Starts starts = Starts::kAll;
};

/// "all", "network", "guess".
std::string startsName(RefinementOptions::Starts s);
/// The inverse of startsName; throws pcl_pwclo::Error naming the value and the choices.
RefinementOptions::Starts parseStarts(const std::string& name);

/// Throws pcl_pwclo::Error naming the option when one is out of range.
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
    int iterations = 0;                                       ///< of the winning start, both passes
    bool valid = false;                                       ///< finite, and enough correspondences every iteration
    std::size_t correspondences = 0;                          ///< pairs of the last iteration
    int start = 0;                      ///< which start won: 0 the first (the network's), 1.. the others
    double fitness = 0.0;               ///< its truncated fitness (m^2; lower is better)
    std::vector<double> start_fitness;  ///< every start's, after refining (infinity: not valid)
    std::string failure;                ///< why it is not valid (empty when valid)
  };
  /// Refines `initial` (source -> target) and each of `other_starts` with options().method (kNone
  /// returns `initial`), the source points weighted by `mask` (points in the source's frame,
  /// weights in intensity; an empty mask weighs every point 1), and returns the best by fitness.
  /// Throws pcl_pwclo::Error when a cloud is missing; a cloud that cannot be prepared (coordinates
  /// beyond the voxel grid's range) gives a result that is not valid, with the reason in `failure`.
  Result refine(const Eigen::Matrix4f& initial, const Mask& mask,
                const std::vector<Eigen::Matrix4f>& other_starts = {});

  /// The same from the source onto `target`, a geometry prepared elsewhere (a local map), with one
  /// weight per downsampled source point (maskWeights; empty: all 1). Needs this project's
  /// registration: throws pcl_pwclo::Error for Refinement::kPclGICP.
  Result refineAgainst(const pcl_pwclo::geometric::ScanGeometry& target, const Eigen::Matrix4f& initial,
                       const std::vector<float>& weights, const std::vector<Eigen::Matrix4f>& other_starts = {});

  /// The downsampled source (prepared on demand) and its weights from `mask` by the rule above.
  const Cloud& sourcePoints();
  std::vector<float> maskWeights(const Mask& mask);
  /// What the source was prepared into (downsampled points, tree, covariances, normals).
  const pcl_pwclo::geometric::ScanGeometry& sourceGeometry();
  /// Clouds prepared (downsampled) since construction; for the caching tests.
  std::size_t prepareCount() const { return prepare_count_; }

 private:
  struct Prepared;
  /// Throws pcl_pwclo::Error naming `which` when the slot holds no cloud.
  static void requireCloud(const std::unique_ptr<Prepared>& slot, const char* which);
  Prepared& prepared(std::unique_ptr<Prepared>& slot, const char* which);
  /// prepared(), with a cloud that cannot be prepared reported by its reason (empty: prepared).
  std::string prepareOrFailure(std::unique_ptr<Prepared>& slot, const char* which);
  /// The prepared cloud's downsampled points as a PCL cloud (sourcePoints, kPclGICP), made once.
  static const Cloud::Ptr& pclPoints(Prepared& p);
  /// kPclGICP: one pass of PCL's GICP with pairs up to max_correspondence_m.
  Result pclGicp(const Eigen::Matrix4f& start, double max_correspondence_m, Prepared& src, Prepared& tgt,
                 const std::vector<float>& w);
  /// The starts through the coarse pass, the best by fitness through the precise pass, onto
  /// `target` (`target_prepared`: the same cloud as PCL's GICP sees it, kPclGICP only).
  Result refineFromStarts(Prepared& src, const pcl_pwclo::geometric::ScanGeometry& target, Prepared* target_prepared,
                          const std::vector<float>& w, const Eigen::Matrix4f& initial,
                          const std::vector<Eigen::Matrix4f>& other_starts);
  /// One pass with pairs up to `distance`, on every source_stride-th source point.
  Result pass(const Eigen::Matrix4f& start, double distance, int source_stride, Prepared& src,
              const pcl_pwclo::geometric::ScanGeometry& target, Prepared* target_prepared, const std::vector<float>& w);

  RefinementOptions options_;
  std::unique_ptr<Prepared> source_, target_;
  std::size_t prepare_count_ = 0;
};

}  // namespace pcl_pwclo
