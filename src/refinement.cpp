#include "pcl_pwclo/refinement.h"

#include <pcl/registration/gicp.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "pcl_pwclo/geometric/scan_geometry.h"
#include "pcl_pwclo/geometric/weighted_alignment.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {
namespace geo = pwclo::geometric;
namespace {

/// Starts closer than this to an earlier one are not refined again (the same basin).
constexpr double kSameStartTranslationM = 0.02;
constexpr double kSameStartRotationRad = 0.1 * M_PI / 180.0;
/// The fitness is measured on every this-many-th source point (a few ms a start).
constexpr int kFitnessStride = 2;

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
  const pwclo::SE3 d = pwclo::inverse(a.cast<double>()) * b.cast<double>();
  return d.topRightCorner<3, 1>().norm() < kSameStartTranslationM && pwclo::rotationAngle(d) < kSameStartRotationRad;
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
  throw pwclo::Error("unknown refinement '" + name + "'; choose none, point-to-plane, gicp, vgicp or pcl-gicp");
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
  if (!(o.degeneracy_ratio >= 0 && o.degeneracy_ratio < 1))
    fail("the degeneracy ratio must be in [0, 1) (0: off), got " + std::to_string(o.degeneracy_ratio));
  if (o.threads < 1) fail("the threads must be at least 1, got " + std::to_string(o.threads));
}

/// One cloud and what the refinement has computed for it so far.
struct MaskWeightedRefinement::Prepared {
  Cloud::ConstPtr raw;
  std::unique_ptr<geo::ScanGeometry> geometry;  // downsampled points, tree, covariances, voxels
  Cloud::Ptr points;                            // the downsampled points as a PCL cloud (sourcePoints)
  pcl::search::KdTree<pcl::PointXYZ>::Ptr pcl_tree;  // kPclGICP: PCL's tree and covariances
  CovarianceGicp::MatricesVectorPtr pcl_covariances;
};

MaskWeightedRefinement::MaskWeightedRefinement() = default;
MaskWeightedRefinement::~MaskWeightedRefinement() = default;

void MaskWeightedRefinement::setOptions(const RefinementOptions& o) {
  validate(o);
  const bool geometry_changed = o.voxel_m != options_.voxel_m || o.neighbours != options_.neighbours;
  options_ = o;
  if (!geometry_changed) return;
  for (auto* slot : {&source_, &target_}) {
    if (*slot) **slot = Prepared{(*slot)->raw, nullptr, nullptr, nullptr, nullptr};
  }
}

void MaskWeightedRefinement::setSource(Cloud::ConstPtr raw) {
  source_ = raw ? std::make_unique<Prepared>(Prepared{raw, nullptr, nullptr, nullptr, nullptr}) : nullptr;
}
void MaskWeightedRefinement::setTarget(Cloud::ConstPtr raw) {
  target_ = raw ? std::make_unique<Prepared>(Prepared{raw, nullptr, nullptr, nullptr, nullptr}) : nullptr;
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
  if (p.geometry) return p;
  pwclo::Points raw(Eigen::Index(p.raw->size()), 3);
  for (std::size_t i = 0; i < p.raw->size(); ++i) raw.row(Eigen::Index(i)) = (*p.raw)[i].getVector3fMap().transpose();
  p.geometry = std::make_unique<geo::ScanGeometry>(raw, geo::GeometryOptions{options_.voxel_m, options_.neighbours});
  p.points.reset(new Cloud);
  const pwclo::Points& pts = p.geometry->points();
  p.points->resize(std::size_t(pts.rows()));
  for (Eigen::Index i = 0; i < pts.rows(); ++i) (*p.points)[std::size_t(i)].getVector3fMap() = pts.row(i).transpose();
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

MaskWeightedRefinement::Result MaskWeightedRefinement::refine(const Eigen::Matrix4f& initial, const Mask& mask,
                                                              const std::vector<Eigen::Matrix4f>& other_starts) {
  Result none;
  none.transform = initial;
  none.valid = true;
  if (options_.method == Refinement::kNone) return none;
  Prepared& src = prepared(source_, "source");
  Prepared& tgt = prepared(target_, "target");
  const std::vector<float> w = maskWeights(mask);
  std::vector<Eigen::Matrix4f> starts{initial};
  for (const Eigen::Matrix4f& s : other_starts) {
    if (!options_.other_starts || !s.allFinite()) continue;
    if (std::none_of(starts.begin(), starts.end(), [&](const Eigen::Matrix4f& k) { return sameStart(k, s); }))
      starts.push_back(s);
  }
  Result best;
  best.transform = initial;
  best.fitness = std::numeric_limits<double>::infinity();
  std::vector<double> fitness(other_starts.size() + 1, std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < starts.size(); ++k) {
    Result r = fromStart(starts[k], src, tgt, w);
    if (!r.valid) continue;
    r.fitness = geo::truncatedFitness(*src.geometry, *tgt.geometry, w, r.transform.cast<double>(),
                                      options_.max_correspondence_m, kFitnessStride);
    // Report the fitness under the caller's numbering (a skipped duplicate start keeps infinity).
    std::size_t caller = 0;
    for (std::size_t i = 0; i < other_starts.size() && k > 0; ++i) {
      if (other_starts[i] == starts[k]) {
        caller = i + 1;
        break;
      }
    }
    fitness[caller] = r.fitness;
    r.start = int(caller);
    if (!best.valid || r.fitness < best.fitness) best = r;
  }
  best.start_fitness = fitness;
  return best;
}

MaskWeightedRefinement::Result MaskWeightedRefinement::fromStart(const Eigen::Matrix4f& start, Prepared& src,
                                                                 Prepared& tgt, const std::vector<float>& w) {
  geo::AlignmentOptions a;
  a.residual = residualOf(options_.method);
  a.max_iterations = options_.max_iterations;
  a.kernel = options_.kernel;
  a.degeneracy_ratio = options_.degeneracy_ratio;
  a.epsilon_translation_m = options_.epsilon_translation_m;
  a.epsilon_rotation_rad = options_.epsilon_rotation_rad;
  a.threads = options_.threads;
  auto pass = [&](const pwclo::SE3& from, double distance) {
    if (options_.method == Refinement::kPclGICP) {
      const Result p = pclGicp(from.cast<float>(), distance, src, tgt, w);
      geo::AlignmentResult g;
      g.transform = p.transform.cast<double>();
      g.iterations = p.iterations;
      g.valid = p.valid;
      return g;
    }
    a.max_correspondence_m = distance;
    a.voxel_m = 2.0 * distance;  // VGICP: a point pairs with the mean of its voxel, within about this
    return geo::alignScans(*src.geometry, *tgt.geometry, w, from, a);
  };
  const pwclo::SE3 s = start.cast<double>();
  geo::AlignmentResult fine;
  int iterations = 0;
  bool coarse_valid = false;
  pwclo::SE3 coarse_transform = s;
  if (options_.coarse_max_correspondence_m > options_.max_correspondence_m) {
    const geo::AlignmentResult coarse = pass(s, options_.coarse_max_correspondence_m);
    iterations += coarse.iterations;
    coarse_valid = coarse.valid;
    if (coarse.valid) coarse_transform = coarse.transform;
  }
  fine = pass(coarse_transform, options_.max_correspondence_m);
  iterations += fine.iterations;
  Result r;
  r.iterations = iterations;
  r.correspondences = fine.correspondences;
  r.valid = fine.valid || coarse_valid;
  r.transform = (fine.valid ? fine.transform : coarse_transform).cast<float>();
  if (!r.valid) r.transform = start;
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
    if (p->points->size() < std::size_t(std::max(30, options_.neighbours))) return r;
    if (p->pcl_covariances) continue;
    p->pcl_tree.reset(new pcl::search::KdTree<pcl::PointXYZ>);
    p->pcl_tree->setInputCloud(p->points);
    p->pcl_covariances.reset(new CovarianceGicp::MatricesVector);
    reg.computeCovariances<pcl::PointXYZ>(p->points, p->pcl_tree, *p->pcl_covariances);
  }
  auto scaled = std::make_shared<CovarianceGicp::MatricesVector>(*src.pcl_covariances);
  for (std::size_t i = 0; i < scaled->size(); ++i) (*scaled)[i] /= double(std::max(w[i], kMinWeight));
  reg.setInputSource(src.points);
  reg.setSourceCovariances(scaled);
  reg.setSearchMethodSource(src.pcl_tree, true);
  reg.setInputTarget(tgt.points);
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
