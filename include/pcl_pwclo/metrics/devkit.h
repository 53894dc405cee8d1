// One segment's error computed the way the KITTI odometry devkit computes it
// (evaluate_odometry.cpp: calcSequenceErrors, rotationError, translationError, over the Matrix
// class of its matrix.h/matrix.cpp), for `pwclo_eval --devkit-precision`.
//
// What is double and what is float, as in the devkit (its matrix.h sets FLOAT to double, and
// loadPoses reads every pose with fscanf "%lf"):
//   double  the poses as read, every 4x4 matrix, the general inverse (devkitInverse), the
//           products (devkitProduct), so dG, dP and the error E;
//   float   E's diagonal a, b, c and its translation dx, dy, dz (rounded from double), the sums
//           a + b + c and dx^2 + dy^2 + dz^2, sqrt, acos, and everything after them (metrics.cpp:
//           the distances along the ground truth, d[f] + L, the division by L, the sums of the means).
// The poses are used exactly as given: a rotation that is not orthonormal is not corrected, since
// the devkit does not correct it either (with float's resolution near trace 3, a 1e-5 change of a
// rotation is the whole rotation error of a good result).
#pragma once

#include "pcl_pwclo/metrics/kitti_metric.h"
#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo {

/// The inverse of a 4x4 matrix as the devkit's Matrix::inv: Gauss-Jordan elimination with full
/// pivoting (the largest |entry| among the rows and columns not yet reduced, the last one in
/// row-major order on a tie; rows swapped to put it on the diagonal) applied to an identity
/// right-hand side, which becomes the inverse; each pivot row is multiplied by 1/pivot, each other
/// row reduced by (entry in the pivot column) x (pivot row). Double precision, no fused
/// multiply-add. It is not the exact rigid inverse [R^T -R^T t]: for a pose whose rotation is not
/// orthonormal the two differ, and the devkit's numbers are those of this one.
/// Throws pcl_pwclo::Error for a singular matrix (a pivot below 1e-20, the devkit's threshold).
SE3 devkitInverse(const SE3& M);

/// The devkit's Matrix product: C(i,j) = sum over k = 0..3, in that order, of A(i,k) B(k,j),
/// accumulated from 0 in double (all 4 rows, the last row [0 0 0 1] included).
SE3 devkitProduct(const SE3& A, const SE3& B);

/// Steps 4-5 of the metric as calcSequenceErrors: dG = inv(G_f) G_last, dP = inv(P_f) P_last,
/// E = inv(dP) dG (devkitInverse, devkitProduct), then
///   r = acos(max(min(0.5 (a + b + c - 1), 1), -1)) with float a, b, c = E00, E11, E22, the sum
///       a + b + c in float, "- 1.0" and "0.5 *" in double, then the float acos (acosf),
///   t = sqrt(dx^2 + dy^2 + dz^2) in float with dx, dy, dz = E03, E13, E23.
/// Both values are float values (returned as double, before the division by L).
SegmentError devkitSegmentError(const SE3& gt_first, const SE3& gt_last, const SE3& result_first,
                                const SE3& result_last);

}  // namespace pcl_pwclo
