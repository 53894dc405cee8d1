// Per-point covariances of a cloud from its k nearest neighbours, plane-regularised as in
// Generalized-ICP (Segal, Haehnel and Thrun, RSS 2009, Sec. III-B): the sample covariance's
// eigenvalues are replaced by (1, 1, epsilon), so that each point is modelled as a small disc on
// the local surface; its normal is the eigenvector of the smallest eigenvalue.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "pcl_pwclo/geometric/kd_tree.h"

namespace pcl_pwclo::geometric {

using Covariances = std::vector<Eigen::Matrix3d>;
using Normals = std::vector<Eigen::Vector3d>;

/// Segal et al.'s epsilon: the disc's thickness against its extent (PCL's GICP uses the same).
constexpr double kPlaneEpsilon = 1e-3;

/// The plane-regularised covariance and the unit normal of every point of tree.points() from its
/// k (>= 3) nearest neighbours (the point itself included). Fewer than 3 points in the cloud: the
/// identity and +z. Throws pcl_pwclo::Error for k < 3.
void estimateCovariances(const KdTree& tree, int k, Covariances& covariances, Normals& normals);

/// The same, one neighbourhood per cell (faster: a search per cell instead of per point): the
/// points of tree.points() are grouped into cubic cells of edge cell_m (a multiple of the
/// downsampling voxel keeps each voxel inside one cell), and each cell's points take the
/// plane-regularised covariance and normal of the k nearest points to their centroid. Throws
/// pcl_pwclo::Error for k < 3 or a cell that is not > 0 (or too small for the cloud's extent).
void estimateSharedCovariances(const KdTree& tree, double cell_m, int k, Covariances& covariances, Normals& normals);

/// The plane regularisation of one sample covariance (eigenvalues -> 1, 1, kPlaneEpsilon); the
/// normal, the eigenvector of the smallest eigenvalue, in `normal` when given.
Eigen::Matrix3d regularisePlane(const Eigen::Matrix3d& sample, Eigen::Vector3d* normal = nullptr);

}  // namespace pcl_pwclo::geometric
