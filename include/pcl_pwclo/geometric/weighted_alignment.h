// The geometric registration's solver: Gauss-Newton on SE(3) over weighted, robust residuals
// between a source and a target ScanGeometry, with one of three residuals:
//   GICP            (Segal et al., RSS 2009, Eq. 2): e = T p - q with q the nearest target point,
//                   cost e^T (C_q + R C_p R^T)^-1 e;
//   voxelised GICP  (Koide et al., ICRA 2021, Eq. 8): q and C_q the mean and mean covariance of the
//                   target voxel holding T p (a hash look-up, no nearest-neighbour search);
//   point-to-plane  (Chen and Medioni 1992): r = n_q . (T p - q), n_q the target point's normal.
// Every residual's squared cost is multiplied by the source point's weight w_i (the embedding
// mask's, paper Sec. 3.4) and by the robust kernel's IRLS weight (robust_kernel.h). Each iteration
// finds the pairs at the current estimate, solves the 6x6 normal equations for a left increment
// (rotation vector, translation) and applies it, until the increment is below the epsilons.
// Correspondence reuse: after an increment that moves a point kReuseRangeM out by less than
// reuse_motion_m, the next iteration keeps the previous pairs (their target indices) instead of
// searching again; the residuals, covariances and Jacobians are always evaluated at the current
// estimate. Near convergence the pairs do not change over millimetres, and the search is most of
// an iteration's time.
//
// Degeneracy: with degeneracy_ratio > 0 the update is kept out of the directions in which the
// residuals hardly constrain the motion (Zhang, Kaess and Singh, "On degeneracy of
// optimization-based state estimation problems", ICRA 2016: the normal equations' eigenvectors
// whose eigenvalue is below degeneracy_ratio x the largest, rotations scaled by 10 m), so there the
// start (the network's estimate) stands: along a straight road of walls and ground, the forward
// motion.
//
// Threads: the residuals are summed in fixed chunks, one per thread, added in chunk order, so a
// run is repeatable for a given thread count, and 1 thread is the plain sequential sum.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "pcl_pwclo/geometric/robust_kernel.h"
#include "pcl_pwclo/geometric/scan_geometry.h"
#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo::geometric {

enum class Residual {
  kGICP,          ///< nearest point, plane-regularised covariances of both (Segal et al.)
  kVoxelGICP,     ///< the target voxel's distribution, one hash look-up (Koide et al.)
  kPointToPlane,  ///< nearest point, distance along its normal
};

/// "gicp", "vgicp", "point-to-plane".
std::string residualName(Residual r);
/// The inverse of residualName; throws pcl_pwclo::Error naming the value and the choices.
Residual parseResidual(const std::string& name);

struct AlignmentOptions {
  Residual residual = Residual::kVoxelGICP;
  int max_iterations = 30;            ///< Gauss-Newton iterations at most (>= 1)
  double max_correspondence_m = 1.0;  ///< GICP, point-to-plane: farther nearest points are not paired
  double voxel_m = 1.0;               ///< voxelised GICP: the target voxels' edge
  RobustKernel kernel = RobustKernel::kGemanMcClure;
  double kernel_scale_m = 0.0;           ///< > 0: a fixed scale; 0: adaptive (robust_kernel.h)
  double kernel_scale_floor_m = 0.1;     ///< the adaptive scale's floor (> 0)
  double degeneracy_ratio = 0.0;         ///< 0: off; else see the header comment (< 1)
  double epsilon_translation_m = 1e-4;   ///< stop when an increment moves less than this ...
  double epsilon_rotation_rad = 1e-5;    ///< ... and turns less than this
  std::size_t min_correspondences = 30;  ///< fewer pairs in an iteration: not valid
  int threads = 1;                       ///< >= 1
  int source_stride = 1;                 ///< use every n-th source point (>= 1; a coarse pass: 4)
  /// Keep the pairs after an increment that moves a point kReuseRangeM out by less than this
  /// (>= 0; 0: search every iteration). GICP and point-to-plane (voxelised GICP has no search).
  double reuse_motion_m = 0.0;
};

/// The range at which reuse_motion_m is measured: |dt| + kReuseRangeM |d theta|.
constexpr double kReuseRangeM = 20.0;

/// Throws pcl_pwclo::Error naming the option when one is out of range.
void validate(const AlignmentOptions& o);

struct AlignmentResult {
  SE3 transform = SE3::Identity();  ///< maps the source's points into the target
  int iterations = 0;
  bool converged = false;           ///< the last increment was below the epsilons
  bool valid = false;               ///< finite, and enough pairs in every iteration
  std::size_t correspondences = 0;  ///< pairs of the last iteration
  double cost = 0.0;                ///< the weighted robust cost of the last iteration
  int degenerate_directions = 0;    ///< of the last iteration's step (degeneracy_ratio > 0)
};

/// Registers `source` onto `target` from `initial`; `weights` holds one weight in [0, 1] per source
/// point (source.size(); empty: all 1). Throws pcl_pwclo::Error for a weight count that does not match.
AlignmentResult alignScans(const ScanGeometry& source, const ScanGeometry& target, const std::vector<float>& weights,
                           const SE3& initial, const AlignmentOptions& options);

/// How well T puts source onto target, comparable between starts: the weighted mean over the
/// source points (every `stride`-th) of the squared distance to the nearest target point,
/// truncated at max_distance_m (an unpaired point counts as max_distance_m^2). Lower is better.
double truncatedFitness(const ScanGeometry& source, const ScanGeometry& target, const std::vector<float>& weights,
                        const SE3& T, double max_distance_m, int stride = 1);

}  // namespace pcl_pwclo::geometric
