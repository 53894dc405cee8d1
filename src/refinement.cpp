#include "pcl_pwclo/refinement.h"

#include <pcl/registration/gicp.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "pcl_pwclo/geometric/scan_geometry.h"
#include "pcl_pwclo/geometric/weighted_alignment.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {
namespace geo = pcl_pwclo::geometric;
namespace {

/// Starts closer than this to an earlier one are not refined again: well inside the coarse pass's
/// basin (its pairs reach 1 m), both lead to the same answer.
constexpr double kSameStartTranslationM = 0.25;
constexpr double kSameStartRotationRad = 1.0 * M_PI / 180.0;
/// The fitness is measured on every this-many-th source point (about a millisecond a start).
constexpr int kFitnessStride = 4;
/// The coarse pass uses every this-many-th source point (the precise pass all of them).
constexpr int kCoarseStride = 4;

/// PCL's GICP with its covariance estimate callable on its own, so that each cloud's covariances
/// are computed once and handed back.
class CovarianceGicp : public pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
 public:
  using pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>::computeCovariances;
  int iterations() const { return nr_iterations_; }
};

/// A weight of 0 would make a singular covariance: kPclGICP divides by at least this.
constexpr float kMinWeight = 1e-3f;

bool sameStart(const Eigen::Matrix4f& a, const Eigen::Matrix4f& b) {
  const pcl_pwclo::SE3 d = pcl_pwclo::inverse(a.cast<double>()) * b.cast<double>();
  return d.topRightCorner<3, 1>().norm() < kSameStartTranslationM &&
         pcl_pwclo::rotationAngle(d) < kSameStartRotationRad;
}

geo::Residual residualOf(Refinement r) {
  switch (r) {
    case Refinement::kPointToPlane:
      return geo::Residual::kPointToPlane;
    case Refinement::kGICP:
      return geo::Residual::kGICP;
    default:
      return geo::Residual::kVoxelGICP;
  }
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
    case Refinement::kVoxelGICP:
      return "vgicp";
    case Refinement::kPclGICP:
      return "pcl-gicp";
  }
  return "none";
}

Refinement parseRefinement(const std::string& name) {
  for (Refinement r : {Refinement::kNone, Refinement::kPointToPlane, Refinement::kGICP, Refinement::kVoxelGICP,
                       Refinement::kPclGICP}) {
    if (name == refinementName(r)) return r;
  }
  throw pcl_pwclo::Error("unknown refinement '" + name + "'; choose none, point-to-plane, gicp, vgicp or pcl-gicp");
}

std::string startsName(RefinementOptions::Starts s) {
  switch (s) {
    case RefinementOptions::Starts::kNetwork:
      return "network";
    case RefinementOptions::Starts::kOthers:
      return "guess";
    default:
      return "all";
  }
}

RefinementOptions::Starts parseStarts(const std::string& name) {
  using S = RefinementOptions::Starts;
  for (S s : {S::kAll, S::kNetwork, S::kOthers}) {
    if (name == startsName(s)) return s;
  }
  throw pcl_pwclo::Error("unknown refinement starts '" + name + "'; choose all, network or guess");
}

void validate(const RefinementOptions& o) {
  auto fail = [](const std::string& what) { throw pcl_pwclo::Error("refinement: " + what); };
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
  if (!(o.degeneracy_ratio >= 0 && o.degeneracy_ratio < 1))
    fail("the degeneracy ratio must be in [0, 1) (0: off), got " + std::to_string(o.degeneracy_ratio));
  if (o.threads < 1) fail("the threads must be at least 1, got " + std::to_string(o.threads));
  if (!(o.covariance_cell_m >= 0) || !std::isfinite(o.covariance_cell_m))
    fail("the covariance cell must be >= 0 m (0: neighbours), got " + std::to_string(o.covariance_cell_m));
  if (o.precise_stride < 1)
    fail("the precise pass's stride must be at least 1, got " + std::to_string(o.precise_stride));
  if (!(o.reuse_motion_m >= 0) || !std::isfinite(o.reuse_motion_m))
    fail("the correspondence reuse motion must be >= 0 m (0: off), got " + std::to_string(o.reuse_motion_m));
}

/// One cloud and what the refinement has computed for it so far.
struct MaskWeightedRefinement::Prepared {
  Cloud::ConstPtr raw;
  std::unique_ptr<geo::ScanGeometry> geometry = nullptr;  // downsampled points, tree, covariances, voxels
  Cloud::Ptr points = nullptr;  // the downsampled points as a PCL cloud, made on demand (pclPoints)
  pcl::search::KdTree<pcl::PointXYZ>::Ptr pcl_tree = nullptr;  // kPclGICP: PCL's tree and covariances
  CovarianceGicp::MatricesVectorPtr pcl_covariances = nullptr;
};

MaskWeightedRefinement::MaskWeightedRefinement() = default;
MaskWeightedRefinement::~MaskWeightedRefinement() = default;

void MaskWeightedRefinement::setOptions(const RefinementOptions& o) {
  validate(o);
  const bool geometry_changed = o.voxel_m != options_.voxel_m || o.neighbours != options_.neighbours ||
                                o.covariance_cell_m != options_.covariance_cell_m;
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

void MaskWeightedRefinement::requireCloud(const std::unique_ptr<Prepared>& slot, const char* which) {
  if (!slot) throw pcl_pwclo::Error(std::string("refinement: no ") + which + " cloud; set it before refining");
}

MaskWeightedRefinement::Prepared& MaskWeightedRefinement::prepared(std::unique_ptr<Prepared>& slot, const char* which) {
  requireCloud(slot, which);
  Prepared& p = *slot;
  if (p.geometry) return p;
  pcl_pwclo::Points raw(Eigen::Index(p.raw->size()), 3);
  for (std::size_t i = 0; i < p.raw->size(); ++i) raw.row(Eigen::Index(i)) = (*p.raw)[i].getVector3fMap().transpose();
  p.geometry = std::make_unique<geo::ScanGeometry>(
      raw, geo::GeometryOptions{options_.voxel_m, options_.neighbours, options_.covariance_cell_m});
  ++prepare_count_;
  return p;
}

const MaskWeightedRefinement::Cloud::Ptr& MaskWeightedRefinement::pclPoints(Prepared& p) {
  if (p.points) return p.points;
  const pcl_pwclo::Points& pts = p.geometry->points();
  p.points.reset(new Cloud);
  p.points->resize(std::size_t(pts.rows()));
  for (Eigen::Index i = 0; i < pts.rows(); ++i) (*p.points)[std::size_t(i)].getVector3fMap() = pts.row(i).transpose();
  return p.points;
}

const MaskWeightedRefinement::Cloud& MaskWeightedRefinement::sourcePoints() {
  return *pclPoints(prepared(source_, "source"));
}

std::vector<float> MaskWeightedRefinement::maskWeights(const Mask& mask) {
  const pcl_pwclo::Points& points = prepared(source_, "source").geometry->points();
  std::vector<float> w(std::size_t(points.rows()), 1.0f);
  if (mask.empty()) return w;
  pcl_pwclo::Points mask_points(Eigen::Index(mask.size()), 3);
  for (std::size_t i = 0; i < mask.size(); ++i) mask_points.row(Eigen::Index(i)) = mask[i].getVector3fMap().transpose();
  const geo::KdTree tree(std::move(mask_points));
  const float uniform = float(mask.size());  // M * w = 1 for a uniform softmax over the M points
  const float radius = float(options_.mask_radius_m);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    float d2 = 0.f;
    const int j = tree.nearest(&points(i, 0), radius, d2);
    if (j >= 0) w[std::size_t(i)] = std::clamp(uniform * mask[std::size_t(j)].intensity, 0.0f, 1.0f);
  }
  return w;
}

namespace {

/// `initial` returned as it is: valid without a refinement (kNone), not valid with `failure`.
MaskWeightedRefinement::Result unrefined(const Eigen::Matrix4f& initial, std::string failure = {}) {
  MaskWeightedRefinement::Result r;
  r.transform = initial;
  r.valid = failure.empty();
  r.failure = std::move(failure);
  return r;
}

}  // namespace

std::string MaskWeightedRefinement::prepareOrFailure(std::unique_ptr<Prepared>& slot, const char* which) {
  try {  // a cloud beyond the voxel grid's range: the refinement gives up, the network's estimate stands
    prepared(slot, which);
    return {};
  } catch (const pcl_pwclo::Error& e) {
    return e.what();
  }
}

MaskWeightedRefinement::Result MaskWeightedRefinement::refine(const Eigen::Matrix4f& initial, const Mask& mask,
                                                              const std::vector<Eigen::Matrix4f>& other_starts) {
  if (options_.method == Refinement::kNone) return unrefined(initial);
  requireCloud(source_, "source");
  requireCloud(target_, "target");
  for (auto [slot, which] : {std::pair{&source_, "source"}, std::pair{&target_, "target"}}) {
    if (std::string failure = prepareOrFailure(*slot, which); !failure.empty()) return unrefined(initial, failure);
  }
  return refineFromStarts(*source_, *target_->geometry, target_.get(), maskWeights(mask), initial, other_starts);
}

MaskWeightedRefinement::Result MaskWeightedRefinement::refineAgainst(const geo::ScanGeometry& target,
                                                                     const Eigen::Matrix4f& initial,
                                                                     const std::vector<float>& weights,
                                                                     const std::vector<Eigen::Matrix4f>& other_starts) {
  if (options_.method == Refinement::kNone) return unrefined(initial);
  if (options_.method == Refinement::kPclGICP) {
    throw pcl_pwclo::Error(
        "refinement: against a prepared target (a local map) it needs this project's registration "
        "(gicp, vgicp or point-to-plane), not pcl-gicp");
  }
  if (std::string failure = prepareOrFailure(source_, "source"); !failure.empty()) return unrefined(initial, failure);
  // Empty weights are all 1 to the solver and the fitness (kPclGICP, which indexes them, is refused above).
  return refineFromStarts(*source_, target, nullptr, weights, initial, other_starts);
}

const geo::ScanGeometry& MaskWeightedRefinement::sourceGeometry() {
  return *prepared(source_, "source").geometry;
}

MaskWeightedRefinement::Result MaskWeightedRefinement::refineFromStarts(
    Prepared& src, const geo::ScanGeometry& tgt, Prepared* tgt_prepared, const std::vector<float>& w,
    const Eigen::Matrix4f& initial, const std::vector<Eigen::Matrix4f>& other_starts) {
  // The starts, by the caller's numbering (0: initial), without repeats of one basin.
  using Starts = RefinementOptions::Starts;
  std::vector<std::size_t> starts;
  if (options_.starts != Starts::kOthers || other_starts.empty()) starts.push_back(0);
  auto start = [&](std::size_t k) { return k == 0 ? initial : other_starts[k - 1]; };
  for (std::size_t k = 1; options_.starts != Starts::kNetwork && k <= other_starts.size(); ++k) {
    if (!start(k).allFinite()) continue;
    if (std::none_of(starts.begin(), starts.end(), [&](std::size_t i) { return sameStart(start(i), start(k)); }))
      starts.push_back(k);
  }
  const bool coarse = options_.coarse_max_correspondence_m > options_.max_correspondence_m;
  // Each start through the coarse pass (or the precise one when there is none), judged by fitness;
  // the best goes on to the precise pass.
  Result best;
  best.transform = initial;
  best.fitness = std::numeric_limits<double>::infinity();
  best.start_fitness.assign(other_starts.size() + 1, std::numeric_limits<double>::infinity());
  for (std::size_t k : starts) {
    Result r = coarse
                   ? pass(start(k), options_.coarse_max_correspondence_m, kCoarseStride, src, tgt, tgt_prepared, w)
                   : pass(start(k), options_.max_correspondence_m, options_.precise_stride, src, tgt, tgt_prepared, w);
    if (!r.valid) {
      if (!best.valid) best.correspondences = std::max(best.correspondences, r.correspondences);
      continue;
    }
    r.fitness = geo::truncatedFitness(*src.geometry, tgt, w, r.transform.cast<double>(), options_.max_correspondence_m,
                                      kFitnessStride);
    r.start = int(k);
    best.start_fitness[k] = r.fitness;
    if (!best.valid || r.fitness < best.fitness) {
      r.start_fitness = std::move(best.start_fitness);
      best = std::move(r);
    }
  }
  if (!best.valid)
    best.failure = "too few correspondences (" + std::to_string(best.correspondences) + ") from every start";
  if (!best.valid || !coarse) return best;
  // The precise pass from the winner; its answer stands when valid, the coarse one's otherwise.
  const Result fine =
      pass(best.transform, options_.max_correspondence_m, options_.precise_stride, src, tgt, tgt_prepared, w);
  best.iterations += fine.iterations;
  best.correspondences = fine.correspondences;
  if (fine.valid) {
    best.transform = fine.transform;
    best.fitness = geo::truncatedFitness(*src.geometry, tgt, w, best.transform.cast<double>(),
                                         options_.max_correspondence_m, kFitnessStride);
  }
  return best;
}

MaskWeightedRefinement::Result MaskWeightedRefinement::pass(const Eigen::Matrix4f& start, double distance,
                                                            int source_stride, Prepared& src,
                                                            const geo::ScanGeometry& tgt, Prepared* tgt_prepared,
                                                            const std::vector<float>& w) {
  if (options_.method == Refinement::kPclGICP) return pclGicp(start, distance, src, *tgt_prepared, w);
  geo::AlignmentOptions a;
  a.residual = residualOf(options_.method);
  a.max_iterations = options_.max_iterations;
  a.kernel = options_.kernel;
  a.degeneracy_ratio = options_.degeneracy_ratio;
  a.epsilon_translation_m = options_.epsilon_translation_m;
  a.epsilon_rotation_rad = options_.epsilon_rotation_rad;
  a.threads = options_.threads;
  a.source_stride = source_stride;
  a.reuse_motion_m = options_.reuse_motion_m;
  a.max_correspondence_m = distance;
  a.voxel_m = 2.0 * distance;  // VGICP: a point pairs with the mean of its voxel, within about this
  const geo::AlignmentResult g = geo::alignScans(*src.geometry, tgt, w, start.cast<double>(), a);
  Result r;
  r.iterations = g.iterations;
  r.correspondences = g.correspondences;
  r.valid = g.valid;
  r.transform = g.valid ? Eigen::Matrix4f(g.transform.cast<float>()) : start;
  return r;
}

// PCL's GICP (Segal et al.) with each cloud's tree and covariances handed in (computed once per
// cloud), the source covariances divided by the mask weights.
MaskWeightedRefinement::Result MaskWeightedRefinement::pclGicp(const Eigen::Matrix4f& start,
                                                               double max_correspondence_m, Prepared& src,
                                                               Prepared& tgt, const std::vector<float>& w) {
  CovarianceGicp reg;
  reg.setCorrespondenceRandomness(options_.neighbours);
  Result r;
  r.transform = start;
  for (Prepared* p : {&src, &tgt}) {
    if (pclPoints(*p)->size() < std::size_t(std::max(30, options_.neighbours))) return r;
    if (p->pcl_covariances) continue;
    p->pcl_tree.reset(new pcl::search::KdTree<pcl::PointXYZ>);
    p->pcl_tree->setInputCloud(pclPoints(*p));
    p->pcl_covariances.reset(new CovarianceGicp::MatricesVector);
    reg.computeCovariances<pcl::PointXYZ>(pclPoints(*p), p->pcl_tree, *p->pcl_covariances);
  }
  auto scaled = std::make_shared<CovarianceGicp::MatricesVector>(*src.pcl_covariances);
  for (std::size_t i = 0; i < scaled->size(); ++i) (*scaled)[i] /= double(std::max(w[i], kMinWeight));
  reg.setInputSource(pclPoints(src));
  reg.setSourceCovariances(scaled);
  reg.setSearchMethodSource(src.pcl_tree, true);
  reg.setInputTarget(pclPoints(tgt));
  reg.setTargetCovariances(tgt.pcl_covariances);
  reg.setSearchMethodTarget(tgt.pcl_tree, true);
  reg.setMaxCorrespondenceDistance(max_correspondence_m);
  reg.setMaximumIterations(options_.max_iterations);
  reg.setTransformationEpsilon(options_.epsilon_translation_m);
  reg.setRotationEpsilon(options_.epsilon_rotation_rad);
  Cloud aligned;
  reg.align(aligned, start);
  r.iterations = reg.iterations();
  r.valid = reg.hasConverged() && reg.getFinalTransformation().allFinite();
  if (r.valid) r.transform = reg.getFinalTransformation();
  return r;
}

}  // namespace pcl_pwclo
