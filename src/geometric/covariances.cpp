#include "pcl_pwclo/geometric/covariances.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <string>

#include "pcl_pwclo/geometric/voxel_downsample.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::geometric {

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
  if (k < 3) throw pcl_pwclo::Error("covariances: the neighbours must be at least 3, got " + std::to_string(k));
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
    throw pcl_pwclo::Error("covariances: the cell must be > 0 m, got " + std::to_string(cell_m));
  const Points& pts = tree.points();
  const std::size_t n = tree.size();
  covariances.assign(n, Eigen::Matrix3d::Identity());
  normals.assign(n, Eigen::Vector3d::UnitZ());
  if (n < 3) return;
  // The cells: their points' centroids (the cells' order that of their first points) and each
  // point's cell, as the voxel downsampling of the points by the cell gives them.
  std::vector<std::uint32_t> cell_of;
  const Points centres = voxelDownsample(pts, cell_m, &cell_of);
  // One neighbourhood a cell, around its centroid; every point of the cell takes its result.
  Covariances cell_covariance(std::size_t(centres.rows()));
  Normals cell_normal(std::size_t(centres.rows()));
  std::vector<std::uint32_t> index;
  std::vector<float> d2;
  for (Eigen::Index c = 0; c < centres.rows(); ++c) {
    tree.knn(&centres(c, 0), k, index, d2);
    cell_covariance[std::size_t(c)] = neighbourhoodCovariance(pts, index, cell_normal[std::size_t(c)]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    covariances[i] = cell_covariance[cell_of[i]];
    normals[i] = cell_normal[cell_of[i]];
  }
}

}  // namespace pcl_pwclo::geometric
