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

void estimateSharedCovariances(const KdTree& tree, double cell_m, int k, Covariances& covariances, Normals& normals) {
  checkNeighbours(k);
  if (!(cell_m > 0) || !std::isfinite(cell_m))
    throw pwclo::Error("covariances: the cell must be > 0 m, got " + std::to_string(cell_m));
  const Points& pts = tree.points();
  const std::size_t n = tree.size();
  covariances.assign(n, Eigen::Matrix3d::Identity());
  normals.assign(n, Eigen::Vector3d::UnitZ());
  if (n < 3) return;
  // The cells and their points' centroids, in the order of the cells' first points.
  const double inv = 1.0 / cell_m;
  std::unordered_map<std::uint64_t, std::uint32_t> slot;
  slot.reserve(n / 2 + 1);
  std::vector<std::uint32_t> cell_of(n);
  std::vector<Eigen::Vector4d> sums;  // x y z count
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f p = pts.row(Eigen::Index(i)).transpose();
    auto [it, fresh] = slot.try_emplace(voxelKey(p, inv, "covariances", cell_m), std::uint32_t(sums.size()));
    if (fresh) sums.emplace_back(Eigen::Vector4d::Zero());
    sums[it->second] += Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
    cell_of[i] = it->second;
  }
  // One neighbourhood a cell, around its centroid; every point of the cell takes its result.
  Covariances cell_covariance(sums.size());
  Normals cell_normal(sums.size());
  std::vector<std::uint32_t> index;
  std::vector<float> d2;
  for (std::size_t c = 0; c < sums.size(); ++c) {
    const Eigen::Vector3f centre = (sums[c].head<3>() / sums[c][3]).cast<float>();
    tree.knn(centre.data(), k, index, d2);
    cell_covariance[c] = neighbourhoodCovariance(pts, index, cell_normal[c]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    covariances[i] = cell_covariance[cell_of[i]];
    normals[i] = cell_normal[cell_of[i]];
  }
}

}  // namespace pwclo::geometric
