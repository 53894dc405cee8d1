// Geometry in double precision: quaternions [w, x, y, z] (Hamilton product), SE(3) as 4x4
// matrices, orthonormalisation, and the LiDAR <-> camera frame conversion of KITTI (docs/design.md,
// "Frames and conventions").
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pcl_pwclo {

/// A quaternion stored as [w, x, y, z], the order of the paper and of its released code.
using Quat = Eigen::Vector4d;
/// A rigid transform as a homogeneous 4x4 matrix [R t; 0 1].
using SE3 = Eigen::Matrix4d;
using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

/// The identity quaternion [1, 0, 0, 0].
Quat quatIdentity();
/// Hamilton product a * b (apply b first, then a, when used as rotations).
Quat quatMultiply(const Quat& a, const Quat& b);
/// Conjugate [w, -x, -y, -z]; the inverse of a unit quaternion.
Quat quatConjugate(const Quat& q);
/// Inverse conj(q) / |q|^2 (throws pcl_pwclo::Error for a zero quaternion).
Quat quatInverse(const Quat& q);
/// q / |q| (throws pcl_pwclo::Error for a zero or non-finite quaternion).
Quat quatNormalize(const Quat& q);
/// Rotation matrix of a unit quaternion (the standard w-first quat2mat).
Mat3 quatToRotation(const Quat& q);
/// Unit quaternion of a rotation matrix, with w >= 0 (Shepperd's method, stable for all angles).
Quat rotationToQuat(const Mat3& R);
/// Rotates p by q: the vector part of q [0, p] q^-1.
Vec3 quatRotate(const Quat& q, const Vec3& p);
/// Rotation about an axis (radians), as a quaternion.
Quat quatFromAxisAngle(const Vec3& axis, double angle_rad);

/// [R t; 0 1] from a rotation and a translation.
SE3 makeSE3(const Mat3& R, const Vec3& t);
/// [R(q) t; 0 1] from a (not necessarily unit) quaternion and a translation.
SE3 makeSE3(const Quat& q, const Vec3& t);
/// a * b.
SE3 compose(const SE3& a, const SE3& b);
/// The exact inverse [R^T  -R^T t; 0 1].
SE3 inverse(const SE3& T);
/// Rotation angle of T in radians, in [0, pi].
double rotationAngle(const SE3& T);
/// The rotation vector (axis x angle, radians; the log map) of a rotation matrix.
Vec3 rotationVector(const Mat3& R);

/// The nearest rotation matrix in the Frobenius norm (SVD; det +1).
Mat3 orthonormalize(const Mat3& R);
/// T with its rotation block replaced by the nearest rotation and its last row set to [0 0 0 1].
SE3 orthonormalize(const SE3& T);
/// max |R^T R - I| over the entries, and |det R - 1|: how far R is from a rotation.
double orthonormalityError(const Mat3& R);

/// A LiDAR-frame transform in the camera frame: Tr * T_lidar * Tr^-1 (Tr: velodyne -> cam0).
SE3 lidarToCamera(const SE3& T_lidar, const SE3& Tr);
/// A camera-frame transform in the LiDAR frame: Tr^-1 * T_cam * Tr.
SE3 cameraToLidar(const SE3& T_cam, const SE3& Tr);

/// T seen in the frame mirrored across its x-z plane (y -> -y): M T M with M = diag(1, -1, 1, 1).
/// If T maps cloud a into cloud b, mirrorY(T) maps mirrored a into mirrored b; a proper rigid
/// transform stays one (the rotation's x and z components change sign, the y one does not).
SE3 mirrorY(const SE3& T);
/// The rigid transform a fraction w of the way from a to b: the rotation by slerp along the shorter
/// arc (Eigen's Quaterniond::slerp), the translation linearly; w = 1/2 is the midpoint.
SE3 interpolatePose(const SE3& a, const SE3& b, double w);

/// The relative transform P_a^-1 * P_b that maps frame b's points into frame a's. P_a is inverted
/// as a general matrix (as the KITTI devkit does), so P_a * relative(P_a, P_b) == P_b even for
/// poses whose rotation is orthonormal only to the digits of a text file.
SE3 relative(const SE3& P_a, const SE3& P_b);

}  // namespace pcl_pwclo
