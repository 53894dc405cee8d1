// A LiDAR scan: N rows of float32 x y z reflectance, the memory layout of a KITTI .bin file.
#pragma once

#include <Eigen/Core>

namespace pcl_pwclo {

/// N x 4 row-major float32: x y z reflectance in the sensor frame (metres; reflectance in [0, 1]).
using Scan = Eigen::Matrix<float, Eigen::Dynamic, 4, Eigen::RowMajor>;
/// N x 3 row-major float32 points (the network's input layout).
using Points = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

}  // namespace pcl_pwclo
