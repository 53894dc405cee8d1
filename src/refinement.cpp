#include "pcl_pwclo/refinement.h"

#include <pcl/common/io.h>
#include <pcl/common/transforms.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/registration/correspondence_estimation.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/transformation_estimation_point_to_plane_lls_weighted.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>

#include "pcl_pwclo/odometry/pcl_baselines.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {
namespace {

using PointN = pcl::PointNormal;
using CloudN = pcl::PointCloud<PointN>;

/// PCL's GICP, with its covariance estimate (k neighbours, plane-regularised; Segal et al. 2009)
/// callable on its own so that each cloud's covariances are computed once and handed back.
class CovarianceGicp : public pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
 public:
  using pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>::computeCovariances;
  int iterations() const { return nr_iterations_; }
};

/// A weight of 0 would make a singular covariance: GICP divides by at least this.
constexpr float kMinWeight = 1e-3f;
/// Fewer pairs than this in an iteration: the refinement gives up (and the network's answer stands).
constexpr std::size_t kMinCorrespondences = 30;

bool finitePoint(const pcl::PointXYZ& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

/// The rotation angle of T's rotation part, in radians.
double rotationAngle(const Eigen::Matrix4f& T) {
  const double c = (double(T(0, 0)) + T(1, 1) + T(2, 2) - 1.0) / 2.0;
  return std::acos(std::clamp(c, -1.0, 1.0));
}

}  // namespace

std::string refinementName(Refinement r) {
  switch (r) {
    case Refinement::kNone:
      return "none";
    case Refinement::kPointToPlane:
      return "point-to-plane";
    case Refinement::kGICP:
      return "gicp";
  }
  return "none";
}

Refinement parseRefinement(const std::string& name) {
  for (Refinement r : {Refinement::kNone, Refinement::kPointToPlane, Refinement::kGICP}) {
    if (name == refinementName(r)) return r;
  }
  throw pwclo::Error("unknown refinement '" + name + "'; choose none, point-to-plane or gicp");
}

void validate(const RefinementOptions& o) {
  auto fail = [](const std::string& what) { throw pwclo::Error("refinement: " + what); };
  if (o.max_iterations < 1) fail("the iterations must be at least 1, got " + std::to_string(o.max_iterations));
  if (!(o.voxel_m > 0) || !std::isfinite(o.voxel_m))
    fail("the voxel size must be > 0 m, got " + std::to_string(o.voxel_m));
  if (!(o.max_correspondence_m > 0) || !std::isfinite(o.max_correspondence_m))
    fail("the maximum correspondence distance must be > 0 m, got " + std::to_string(o.max_correspondence_m));
  if (o.neighbours < 3)
    fail("the neighbours of a normal / covariance must be at least 3, got " + std::to_string(o.neighbours));
  if (!(o.epsilon_translation_m >= 0) || !(o.epsilon_rotation_rad >= 0)) fail("the epsilons must be >= 0");
  if (!(o.coarse_max_correspondence_m >= 0) || !std::isfinite(o.coarse_max_correspondence_m))
    fail("the coarse maximum correspondence distance must be >= 0 m (0: off), got " +
         std::to_string(o.coarse_max_correspondence_m));
  if (!(o.mask_radius_m >= 0)) fail("the mask radius must be >= 0 m, got " + std::to_string(o.mask_radius_m));
}

/// One cloud and what the refinement has computed for it so far.
struct MaskWeightedRefinement::Prepared {
  Cloud::ConstPtr raw;
  Cloud::Ptr points;                              // finite, voxel-downsampled
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree;   // over points (GICP)
  CovarianceGicp::MatricesVectorPtr covariances;  // of points (GICP)
  CloudN::Ptr planar;                             // points with a normal (point-to-plane target)
  pcl::search::KdTree<PointN>::Ptr planar_tree;   // over planar
};

MaskWeightedRefinement::MaskWeightedRefinement() = default;
MaskWeightedRefinement::~MaskWeightedRefinement() = default;

void MaskWeightedRefinement::setOptions(const RefinementOptions& o) {
  validate(o);
  const bool geometry_changed = o.voxel_m != options_.voxel_m || o.neighbours != options_.neighbours;
  options_ = o;
  if (!geometry_changed) return;
  for (auto* slot : {&source_, &target_}) {
    if (*slot) **slot = Prepared{(*slot)->raw};
  }
}

void MaskWeightedRefinement::setSource(Cloud::ConstPtr raw) {
  source_ = raw ? std::make_unique<Prepared>(Prepared{raw}) : nullptr;
}
void MaskWeightedRefinement::setTarget(Cloud::ConstPtr raw) {
  target_ = raw ? std::make_unique<Prepared>(Prepared{raw}) : nullptr;
}
bool MaskWeightedRefinement::hasSource() const {
  return source_ != nullptr;
}
bool MaskWeightedRefinement::hasTarget() const {
  return target_ != nullptr;
}
void MaskWeightedRefinement::clearSource() {
  source_.reset();
}
void MaskWeightedRefinement::clearTarget() {
  target_.reset();
}
void MaskWeightedRefinement::swap() {
  std::swap(source_, target_);
}

MaskWeightedRefinement::Prepared& MaskWeightedRefinement::prepared(std::unique_ptr<Prepared>& slot, const char* which) {
  if (!slot) throw pwclo::Error(std::string("refinement: no ") + which + " cloud; set it before refining");
  Prepared& p = *slot;
  if (p.points) return p;
  Cloud::Ptr finite(new Cloud);
  finite->reserve(p.raw->size());
  for (const auto& q : *p.raw) {
    if (finitePoint(q)) finite->push_back(q);
  }
  p.points.reset(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  const float leaf = float(options_.voxel_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setInputCloud(finite);
  grid.filter(*p.points);
  ++prepare_count_;
  return p;
}

const MaskWeightedRefinement::Cloud& MaskWeightedRefinement::sourcePoints() {
  return *prepared(source_, "source").points;
}

std::vector<float> MaskWeightedRefinement::maskWeights(const Mask& mask) {
  const Cloud& points = sourcePoints();
  std::vector<float> w(points.size(), 1.0f);
  if (mask.empty()) return w;
  Mask::Ptr m(new Mask(mask));
  pcl::search::KdTree<pcl::PointXYZI> tree;
  tree.setInputCloud(m);
  const float uniform = float(mask.size());  // M * w = 1 for a uniform softmax over the M points
  const float r2 = float(options_.mask_radius_m * options_.mask_radius_m);
  pcl::Indices index(1);
  std::vector<float> d2(1);
  for (std::size_t i = 0; i < points.size(); ++i) {
    pcl::PointXYZI q;
    q.getVector3fMap() = points[i].getVector3fMap();
    if (tree.nearestKSearch(q, 1, index, d2) == 1 && d2[0] <= r2) {
      w[i] = std::clamp(uniform * (*m)[std::size_t(index[0])].intensity, 0.0f, 1.0f);
    }
  }
  return w;
}

MaskWeightedRefinement::Result MaskWeightedRefinement::refine(const Eigen::Matrix4f& initial, const Mask& mask) {
  Result none;
  none.transform = initial;
  none.valid = true;
  if (options_.method == Refinement::kNone) return none;
  Prepared& src = prepared(source_, "source");
  Prepared& tgt = prepared(target_, "target");
  const std::vector<float> w = maskWeights(mask);
  if (options_.coarse_max_correspondence_m <= options_.max_correspondence_m)
    return pass(initial, options_.max_correspondence_m, src, tgt, w);
  // Coarse to fine: the wide pass pulls a far-off estimate into the precise pass's basin.
  Result coarse = pass(initial, options_.coarse_max_correspondence_m, src, tgt, w);
  Result fine = pass(coarse.valid ? coarse.transform : initial, options_.max_correspondence_m, src, tgt, w);
  Result& kept = !fine.valid && coarse.valid ? coarse : fine;
  kept.iterations = coarse.iterations + fine.iterations;
  return kept;
}

MaskWeightedRefinement::Result MaskWeightedRefinement::pass(const Eigen::Matrix4f& initial, double max_correspondence_m,
                                                            Prepared& src, Prepared& tgt, const std::vector<float>& w) {
  Result r = options_.method == Refinement::kGICP ? gicp(initial, max_correspondence_m, src, tgt, w)
                                                  : pointToPlane(initial, max_correspondence_m, src, tgt, w);
  if (!r.transform.allFinite()) {
    r.valid = false;
    r.transform = initial;
  }
  return r;
}

// Point-to-plane ICP (Chen and Medioni): per iteration, nearest neighbours within the maximum
// distance (pcl::registration::CorrespondenceEstimation, the target's cached tree), then PCL's
// weighted linear least squares. That estimator scales each pair's normal, and so its residual,
// by the weight, so the pair's squared residual counts sqrt(w)^2 = w.
MaskWeightedRefinement::Result MaskWeightedRefinement::pointToPlane(const Eigen::Matrix4f& initial,
                                                                    double max_correspondence_m, Prepared& src,
                                                                    Prepared& tgt, const std::vector<float>& w) {
  if (!tgt.planar) {
    tgt.planar = estimateNormals(tgt.points, options_.neighbours);
    tgt.planar_tree.reset(new pcl::search::KdTree<PointN>);
    tgt.planar_tree->setInputCloud(tgt.planar);
  }
  Result r;
  r.transform = initial;
  if (tgt.planar->size() < kMinCorrespondences || src.points->size() < kMinCorrespondences) return r;
  CloudN source;
  pcl::copyPointCloud(*src.points, source);
  CloudN::Ptr moved(new CloudN);
  pcl::registration::CorrespondenceEstimation<PointN, PointN> estimation;
  estimation.setInputTarget(tgt.planar);
  estimation.setSearchMethodTarget(tgt.planar_tree, true);
  pcl::registration::TransformationEstimationPointToPlaneLLSWeighted<PointN, PointN> solver;
  pcl::Correspondences pairs;
  for (r.iterations = 1; r.iterations <= options_.max_iterations; ++r.iterations) {
    pcl::transformPointCloud(source, *moved, r.transform);
    estimation.setInputSource(moved);
    estimation.determineCorrespondences(pairs, max_correspondence_m);
    r.correspondences = pairs.size();
    if (pairs.size() < kMinCorrespondences) return r;  // not valid
    for (auto& c : pairs) c.weight = std::sqrt(w[std::size_t(c.index_query)]);
    Eigen::Matrix4f step = Eigen::Matrix4f::Identity();
    solver.estimateRigidTransformation(*moved, *tgt.planar, pairs, step);
    r.transform = step * r.transform;
    if (step.block<3, 1>(0, 3).norm() < options_.epsilon_translation_m &&
        rotationAngle(step) < options_.epsilon_rotation_rad)
      break;
  }
  r.iterations = std::min(r.iterations, options_.max_iterations);
  r.valid = true;
  return r;
}

// GICP (Segal et al.): PCL's own, with each cloud's tree and covariances handed in (computed once
// per cloud), the source covariances divided by the mask weights.
MaskWeightedRefinement::Result MaskWeightedRefinement::gicp(const Eigen::Matrix4f& initial, double max_correspondence_m,
                                                            Prepared& src, Prepared& tgt, const std::vector<float>& w) {
  CovarianceGicp reg;
  reg.setCorrespondenceRandomness(options_.neighbours);
  Result r;
  r.transform = initial;
  for (Prepared* p : {&src, &tgt}) {
    if (p->points->size() < std::max<std::size_t>(kMinCorrespondences, std::size_t(options_.neighbours))) return r;
    if (p->covariances) continue;
    p->tree.reset(new pcl::search::KdTree<pcl::PointXYZ>);
    p->tree->setInputCloud(p->points);
    p->covariances.reset(new CovarianceGicp::MatricesVector);
    reg.computeCovariances<pcl::PointXYZ>(p->points, p->tree, *p->covariances);
  }
  auto scaled = std::make_shared<CovarianceGicp::MatricesVector>(*src.covariances);
  for (std::size_t i = 0; i < scaled->size(); ++i) (*scaled)[i] /= double(std::max(w[i], kMinWeight));
  reg.setInputSource(src.points);
  reg.setSourceCovariances(scaled);
  reg.setSearchMethodSource(src.tree, true);
  reg.setInputTarget(tgt.points);
  reg.setTargetCovariances(tgt.covariances);
  reg.setSearchMethodTarget(tgt.tree, true);
  reg.setMaxCorrespondenceDistance(max_correspondence_m);
  reg.setMaximumIterations(options_.max_iterations);
  reg.setTransformationEpsilon(options_.epsilon_translation_m);
  reg.setRotationEpsilon(options_.epsilon_rotation_rad);
  Cloud aligned;
  reg.align(aligned, initial);
  r.iterations = reg.iterations();
  r.valid = reg.hasConverged();
  if (r.valid) r.transform = reg.getFinalTransformation();
  return r;
}

}  // namespace pcl_pwclo
