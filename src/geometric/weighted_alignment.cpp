#include "pcl_pwclo/geometric/weighted_alignment.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>
#include <thread>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::geometric {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat36 = Eigen::Matrix<double, 3, 6>;

/// The rotations' length scale of the degeneracy test: a rotation of 1 rad counts as 10 m.
constexpr double kDegeneracyLength = 10.0;

/// The normal equations of one chunk of source points.
struct Sums {
  Mat6 H = Mat6::Zero();
  Vec6 b = Vec6::Zero();
  double cost = 0.0;
  std::size_t pairs = 0;
  std::vector<double> lengths;  // the paired residuals' lengths (the adaptive kernel's input)
};

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

/// Each source point's target pair (-1: none), and whether the next iteration searches again.
struct Pairs {
  std::vector<int> target;
  bool search = true;
};

/// The pairs and normal equations of source points [begin, end) at T.
void linearise(const ScanGeometry& src, const ScanGeometry& tgt, const std::vector<float>& w, const SE3& T,
               const AlignmentOptions& o, double scale, std::size_t begin, std::size_t end, Pairs& pairs, Sums& s) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  const Points& P = src.points();
  const Points& Q = tgt.points();
  const float max_d = float(o.max_correspondence_m);
  const VoxelDistributions* voxels = o.residual == Residual::kVoxelGICP ? &tgt.voxels(o.voxel_m) : nullptr;
  s.lengths.reserve(end - begin);
  const std::size_t stride = std::size_t(o.source_stride);
  for (std::size_t i = (begin + stride - 1) / stride * stride; i < end; i += stride) {
    const double wi = w.empty() ? 1.0 : double(w[i]);
    if (wi <= 0.0) continue;
    const Eigen::Vector3d q = R * P.row(Eigen::Index(i)).transpose().cast<double>() + t;
    const Eigen::Vector3f qf = q.cast<float>();
    Eigen::Vector3d m;
    int j = -1;
    if (voxels) {
      j = voxels->find(qf);
      if (j < 0) continue;
      m = voxels->mean(j);
    } else {
      if (pairs.search) {
        float d2 = 0.f;
        pairs.target[i] = tgt.tree().nearest(qf.data(), max_d, d2);
      }
      j = pairs.target[i];
      if (j < 0) continue;
      m = Q.row(j).transpose().cast<double>();
    }
    const Eigen::Vector3d e = q - m;
    Mat36 J;
    J.leftCols<3>() = -skew(q);
    J.rightCols<3>().setIdentity();
    if (o.residual == Residual::kPointToPlane) {
      const Eigen::Vector3d& n = tgt.normals()[std::size_t(j)];
      const double r = n.dot(e);
      const Eigen::Matrix<double, 1, 6> Jr = n.transpose() * J;
      const double k = wi * robustWeight(o.kernel, std::abs(r), scale);
      s.H.noalias() += k * Jr.transpose() * Jr;
      s.b.noalias() += k * r * Jr.transpose();
      s.cost += k * r * r;
      s.lengths.push_back(std::abs(r));
    } else {
      const Eigen::Matrix3d& Cq = voxels ? voxels->covariance(j) : tgt.covariances()[std::size_t(j)];
      const Eigen::Matrix3d C = Cq + R * src.covariances()[i] * R.transpose();
      const Eigen::Matrix3d Omega = C.inverse();
      const double len = e.norm();
      const double k = wi * robustWeight(o.kernel, len, scale);
      const Mat36 OJ = Omega * J;
      s.H.noalias() += k * J.transpose() * OJ;
      s.b.noalias() += k * OJ.transpose() * e;
      s.cost += k * e.dot(Omega * e);
      s.lengths.push_back(len);
    }
    ++s.pairs;
  }
}

/// Sums over all source points, in `threads` fixed chunks added in order.
Sums lineariseAll(const ScanGeometry& src, const ScanGeometry& tgt, const std::vector<float>& w, const SE3& T,
                  const AlignmentOptions& o, double scale, Pairs& pairs) {
  const std::size_t n = src.size();
  const int chunks = int(std::max<std::size_t>(1, std::min<std::size_t>(std::size_t(o.threads), n)));
  std::vector<Sums> part(static_cast<std::size_t>(chunks));
  auto range = [&](int c) { return std::size_t(double(n) * c / chunks); };
  if (chunks == 1) {
    linearise(src, tgt, w, T, o, scale, 0, n, pairs, part[0]);
  } else {
    if (o.residual == Residual::kVoxelGICP) tgt.voxels(o.voxel_m);  // built before the threads share it
    std::vector<std::thread> pool;
    for (int c = 1; c < chunks; ++c) {
      pool.emplace_back(
          [&, c] { linearise(src, tgt, w, T, o, scale, range(c), range(c + 1), pairs, part[std::size_t(c)]); });
    }
    linearise(src, tgt, w, T, o, scale, 0, range(1), pairs, part[0]);
    for (auto& th : pool) th.join();
  }
  Sums all = std::move(part[0]);
  for (std::size_t c = 1; c < part.size(); ++c) {
    all.H += part[c].H;
    all.b += part[c].b;
    all.cost += part[c].cost;
    all.pairs += part[c].pairs;
    all.lengths.insert(all.lengths.end(), part[c].lengths.begin(), part[c].lengths.end());
  }
  return all;
}

/// The Gauss-Newton step (rotation vector, translation) from H dx = -b, kept out of the degenerate
/// directions when ratio > 0; their count in `degenerate`.
Vec6 solveStep(const Mat6& H, const Vec6& b, double ratio, int& degenerate) {
  degenerate = 0;
  if (ratio <= 0.0) return H.ldlt().solve(-b);
  Vec6 d;
  d << kDegeneracyLength, kDegeneracyLength, kDegeneracyLength, 1, 1, 1;
  const Mat6 Hs = d.cwiseInverse().asDiagonal() * H * d.cwiseInverse().asDiagonal();
  const Vec6 bs = d.cwiseInverse().asDiagonal() * b;
  Eigen::SelfAdjointEigenSolver<Mat6> eig(Hs);
  const Vec6& lambda = eig.eigenvalues();  // ascending
  const double keep = ratio * lambda[5];
  Vec6 xs = Vec6::Zero();
  for (int k = 0; k < 6; ++k) {
    if (lambda[k] <= keep || lambda[k] <= 0.0) {
      ++degenerate;
      continue;
    }
    const Vec6 v = eig.eigenvectors().col(k);
    xs -= v * (v.dot(bs) / lambda[k]);
  }
  return d.cwiseInverse().asDiagonal() * xs;
}

SE3 increment(const Vec6& x) {
  SE3 D = SE3::Identity();
  const double angle = x.head<3>().norm();
  if (angle > 0) D.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle, x.head<3>() / angle).toRotationMatrix();
  D.topRightCorner<3, 1>() = x.tail<3>();
  return D;
}

}  // namespace

std::string residualName(Residual r) {
  switch (r) {
    case Residual::kGICP:
      return "gicp";
    case Residual::kVoxelGICP:
      return "vgicp";
    case Residual::kPointToPlane:
      return "point-to-plane";
  }
  return "vgicp";
}

Residual parseResidual(const std::string& name) {
  for (Residual r : {Residual::kGICP, Residual::kVoxelGICP, Residual::kPointToPlane}) {
    if (name == residualName(r)) return r;
  }
  throw pcl_pwclo::Error("unknown residual '" + name + "'; choose gicp, vgicp or point-to-plane");
}

void validate(const AlignmentOptions& o) {
  auto fail = [](const std::string& what) { throw pcl_pwclo::Error("geometric registration: " + what); };
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (o.max_iterations < 1) fail("the iterations must be at least 1, got " + std::to_string(o.max_iterations));
  if (!positive(o.max_correspondence_m))
    fail("the maximum correspondence distance must be > 0 m, got " + std::to_string(o.max_correspondence_m));
  if (!positive(o.voxel_m)) fail("the voxelised GICP voxel must be > 0 m, got " + std::to_string(o.voxel_m));
  if (!(o.kernel_scale_m >= 0) || !std::isfinite(o.kernel_scale_m))
    fail("the robust kernel's scale must be >= 0 m (0: adaptive), got " + std::to_string(o.kernel_scale_m));
  if (!positive(o.kernel_scale_floor_m))
    fail("the robust kernel's scale floor must be > 0 m, got " + std::to_string(o.kernel_scale_floor_m));
  if (!(o.degeneracy_ratio >= 0 && o.degeneracy_ratio < 1))
    fail("the degeneracy ratio must be in [0, 1) (0: off), got " + std::to_string(o.degeneracy_ratio));
  if (!(o.epsilon_translation_m >= 0) || !(o.epsilon_rotation_rad >= 0)) fail("the epsilons must be >= 0");
  if (o.threads < 1) fail("the threads must be at least 1, got " + std::to_string(o.threads));
  if (o.source_stride < 1) fail("the source stride must be at least 1, got " + std::to_string(o.source_stride));
  if (!(o.reuse_motion_m >= 0) || !std::isfinite(o.reuse_motion_m))
    fail("the correspondence reuse motion must be >= 0 m (0: off), got " + std::to_string(o.reuse_motion_m));
}

AlignmentResult alignScans(const ScanGeometry& source, const ScanGeometry& target, const std::vector<float>& weights,
                           const SE3& initial, const AlignmentOptions& o) {
  validate(o);
  if (!weights.empty() && weights.size() != source.size()) {
    throw pcl_pwclo::Error("geometric registration: " + std::to_string(weights.size()) + " weights for " +
                           std::to_string(source.size()) + " source points; give one per point or none");
  }
  AlignmentResult r;
  r.transform = initial;
  // The first iteration's adaptive scale: the pairing distance (hardly any down-weighting).
  double scale =
      o.kernel_scale_m > 0
          ? o.kernel_scale_m
          : std::max(o.kernel_scale_floor_m, o.residual == Residual::kVoxelGICP ? o.voxel_m : o.max_correspondence_m);
  Pairs pairs;
  pairs.target.assign(o.residual == Residual::kVoxelGICP ? 0 : source.size(), -1);
  for (r.iterations = 1; r.iterations <= o.max_iterations; ++r.iterations) {
    Sums s = lineariseAll(source, target, weights, r.transform, o, scale, pairs);
    r.correspondences = s.pairs;
    r.cost = s.cost;
    if (s.pairs < o.min_correspondences) return r;  // not valid
    const Vec6 x = solveStep(s.H, s.b, o.degeneracy_ratio, r.degenerate_directions);
    if (!x.allFinite()) return r;
    r.transform = increment(x) * r.transform;
    pairs.search = x.tail<3>().norm() + kReuseRangeM * x.head<3>().norm() >= o.reuse_motion_m;
    if (o.kernel_scale_m <= 0) scale = adaptiveScale(s.lengths, o.kernel_scale_floor_m);
    if (x.tail<3>().norm() < o.epsilon_translation_m && x.head<3>().norm() < o.epsilon_rotation_rad) {
      r.converged = true;
      break;
    }
  }
  r.iterations = std::min(r.iterations, o.max_iterations);
  r.valid = r.transform.allFinite();
  if (!r.valid) r.transform = initial;
  return r;
}

double truncatedFitness(const ScanGeometry& source, const ScanGeometry& target, const std::vector<float>& weights,
                        const SE3& T, double max_distance_m, int stride) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  const double cap = max_distance_m * max_distance_m;
  double sum = 0.0, total = 0.0;
  for (std::size_t i = 0; i < source.size(); i += std::size_t(std::max(stride, 1))) {
    const double wi = weights.empty() ? 1.0 : double(weights[i]);
    if (wi <= 0.0) continue;
    const Eigen::Vector3f q = (R * source.points().row(Eigen::Index(i)).transpose().cast<double>() + t).cast<float>();
    float d2 = 0.f;
    const int j = target.tree().nearest(q.data(), float(max_distance_m), d2);
    sum += wi * (j < 0 ? cap : std::min(double(d2), cap));
    total += wi;
  }
  return total > 0 ? sum / total : cap;
}

}  // namespace pcl_pwclo::geometric
