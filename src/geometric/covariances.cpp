#include "pcl_pwclo/geometric/covariances.h"

#include <Eigen/Eigenvalues>

#include <string>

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

void estimateCovariances(const KdTree& tree, int k, Covariances& covariances, Normals& normals) {
  if (k < 3) throw pwclo::Error("covariances: the neighbours must be at least 3, got " + std::to_string(k));
  const Points& pts = tree.points();
  const std::size_t n = tree.size();
  covariances.assign(n, Eigen::Matrix3d::Identity());
  normals.assign(n, Eigen::Vector3d::UnitZ());
  if (n < 3) return;
  std::vector<std::uint32_t> index;
  std::vector<float> d2;
  for (std::size_t i = 0; i < n; ++i) {
    tree.knn(&pts(Eigen::Index(i), 0), k, index, d2);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    for (std::uint32_t j : index) {
      const Eigen::Vector3d p = pts.row(Eigen::Index(j)).transpose().cast<double>();
      mean += p;
      second += p * p.transpose();
    }
    const double m = double(index.size());
    mean /= m;
    const Eigen::Matrix3d sample = second / m - mean * mean.transpose();
    covariances[i] = regularisePlane(sample, &normals[i]);
  }
}

}  // namespace pwclo::geometric
