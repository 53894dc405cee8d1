#include "pcl_pwclo/geometric/covariances.h"

#include <Eigen/Eigenvalues>

#include <string>
#include <unordered_map>

#include "geometric/voxel_key.h"

#include "pcl_pwclo/util/error.h"

namespace pwclo::geometric {

Eigen::Matrix3d regularisePlane(const Eigen::Matrix3d& sample, Eigen::Vector3d* normal) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(sample);  // eigenvalues ascending
  const Eigen::Matrix3d& V = eig.eigenvectors();
  if (normal) *normal = V.col(0);
  const Eigen::Vector3d values(kPlaneEpsilon, 1.0, 1.0);
  return V * values.asDiagonal() * V.transpose();
}

/// The neighbour search's approximation (nanoflann's eps): measured on a generated urban scan,
/// about 0.4x the exact search's time, and the same registration errors (tests).
constexpr float kApproximation = 0.0f;

namespace {

/// The plane-regularised covariance of points j in `index` of `pts`.
Eigen::Matrix3d neighbourhoodCovariance(const Points& pts, const std::vector<std::uint32_t>& index,
                                        Eigen::Vector3d& normal) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (std::uint32_t j : index) {
    const Eigen::Vector3d p = pts.row(Eigen::Index(j)).transpose().cast<double>();
    mean += p;
    second += p * p.transpose();
  }
  const double m = double(index.size());
  mean /= m;
  return regularisePlane(second / m - mean * mean.transpose(), &normal);
}

void checkNeighbours(int k) {
  if (k < 3) throw pwclo::Error("covariances: the neighbours must be at least 3, got " + std::to_string(k));
}

}  // namespace

void estimateCovariances(const KdTree& tree, int k, Covariances& covariances, Normals& normals) {
  checkNeighbours(k);
  const Points& pts = tree.points();
  const std::size_t n = tree.size();
  covariances.assign(n, Eigen::Matrix3d::Identity());
  normals.assign(n, Eigen::Vector3d::UnitZ());
  if (n < 3) return;
  std::vector<std::uint32_t> index;
  std::vector<float> d2;
  for (std::size_t i = 0; i < n; ++i) {
    tree.knn(&pts(Eigen::Index(i), 0), k, index, d2);
    covariances[i] = neighbourhoodCovariance(pts, index, normals[i]);
  }
}

void estimateCovariancesFromCells(const Points& raw, const KdTree& tree, double cell_m, int k, Covariances& covariances,
                                  Normals& normals) {
  checkNeighbours(k);
  if (!(cell_m > 0) || !std::isfinite(cell_m))
    throw pwclo::Error("covariances: the cell must be > 0 m, got " + std::to_string(cell_m));
  const double inv = 1.0 / cell_m;
  // Per cell: the sum of the points, of their outer products (relative to the cell's first point,
  // for precision far from the origin) and their count.
  struct Moments {
    Eigen::Vector3d origin, sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    double count = 0.0;
  };
  std::unordered_map<std::uint64_t, std::uint32_t> slot;
  slot.reserve(std::size_t(raw.rows()) / 8 + 1);
  std::vector<Moments> cells;
  for (Eigen::Index i = 0; i < raw.rows(); ++i) {
    const Eigen::Vector3f p = raw.row(i).transpose();
    if (!p.allFinite()) continue;
    auto [it, fresh] = slot.try_emplace(voxelKey(p, inv, "covariances", cell_m), std::uint32_t(cells.size()));
    if (fresh) cells.push_back(Moments{p.cast<double>()});
    Moments& c = cells[it->second];
    const Eigen::Vector3d q = p.cast<double>() - c.origin;
    c.sum += q;
    c.outer += q * q.transpose();
    c.count += 1.0;
  }
  const Points& pts = tree.points();
  const std::size_t n = tree.size();
  covariances.assign(n, Eigen::Matrix3d::Identity());
  normals.assign(n, Eigen::Vector3d::UnitZ());
  std::vector<std::uint32_t> index;
  std::vector<float> d2;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f p = pts.row(Eigen::Index(i)).transpose();
    const auto it = slot.find(packVoxelKey(voxelIndex(p, inv)));
    if (it != slot.end() && cells[it->second].count >= kMinCellPoints) {
      const Moments& c = cells[it->second];
      const Eigen::Vector3d mean = c.sum / c.count;
      covariances[i] = regularisePlane(c.outer / c.count - mean * mean.transpose(), &normals[i]);
    } else if (n >= 3) {
      tree.knn(&pts(Eigen::Index(i), 0), k, index, d2);
      covariances[i] = neighbourhoodCovariance(pts, index, normals[i]);
    }
  }
}

}  // namespace pwclo::geometric
