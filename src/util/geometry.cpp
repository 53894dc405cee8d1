#include "pcl_pwclo/util/geometry.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {

Quat quatIdentity() {
  return Quat(1.0, 0.0, 0.0, 0.0);
}

Quat quatMultiply(const Quat& a, const Quat& b) {
  // Hamilton product, [w, x, y, z] layout.
  return Quat(
      a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3], a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
      a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1], a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]);
}

Quat quatConjugate(const Quat& q) {
  return Quat(q[0], -q[1], -q[2], -q[3]);
}

Quat quatInverse(const Quat& q) {
  const double n2 = q.squaredNorm();
  if (!(n2 > 0.0) || !std::isfinite(n2)) {
    throw Error("quatInverse: the quaternion has zero or non-finite norm; it has no inverse");
  }
  return quatConjugate(q) / n2;
}

Quat quatNormalize(const Quat& q) {
  const double n = q.norm();
  if (!(n > 0.0) || !std::isfinite(n)) {
    std::ostringstream msg;
    msg << "quatNormalize: cannot normalise the quaternion [" << q.transpose() << "] (zero or non-finite norm)";
    throw Error(msg.str());
  }
  return q / n;
}

Mat3 quatToRotation(const Quat& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Mat3 R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), 2 * (x * y + w * z), 1 - 2 * (x * x + z * z),
      2 * (y * z - w * x), 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return R;
}

Quat rotationToQuat(const Mat3& R) {
  // Shepperd: pick the largest of 4w^2, 4x^2, 4y^2, 4z^2 to divide by.
  const double tr = R.trace();
  Quat q;
  if (tr >= R(0, 0) && tr >= R(1, 1) && tr >= R(2, 2)) {
    const double s = std::sqrt(1.0 + tr) * 2.0;
    q << 0.25 * s, (R(2, 1) - R(1, 2)) / s, (R(0, 2) - R(2, 0)) / s, (R(1, 0) - R(0, 1)) / s;
  } else if (R(0, 0) >= R(1, 1) && R(0, 0) >= R(2, 2)) {
    const double s = std::sqrt(1.0 + R(0, 0) - R(1, 1) - R(2, 2)) * 2.0;
    q << (R(2, 1) - R(1, 2)) / s, 0.25 * s, (R(0, 1) + R(1, 0)) / s, (R(0, 2) + R(2, 0)) / s;
  } else if (R(1, 1) >= R(2, 2)) {
    const double s = std::sqrt(1.0 + R(1, 1) - R(0, 0) - R(2, 2)) * 2.0;
    q << (R(0, 2) - R(2, 0)) / s, (R(0, 1) + R(1, 0)) / s, 0.25 * s, (R(1, 2) + R(2, 1)) / s;
  } else {
    const double s = std::sqrt(1.0 + R(2, 2) - R(0, 0) - R(1, 1)) * 2.0;
    q << (R(1, 0) - R(0, 1)) / s, (R(0, 2) + R(2, 0)) / s, (R(1, 2) + R(2, 1)) / s, 0.25 * s;
  }
  if (q[0] < 0.0) q = -q;
  return q.normalized();
}

Vec3 quatRotate(const Quat& q, const Vec3& p) {
  const Quat r = quatMultiply(quatMultiply(q, Quat(0.0, p.x(), p.y(), p.z())), quatInverse(q));
  return r.tail<3>();
}

Quat quatFromAxisAngle(const Vec3& axis, double angle_rad) {
  const Vec3 a = axis.normalized();
  const double s = std::sin(0.5 * angle_rad);
  return Quat(std::cos(0.5 * angle_rad), s * a.x(), s * a.y(), s * a.z());
}

SE3 makeSE3(const Mat3& R, const Vec3& t) {
  SE3 T = SE3::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = t;
  return T;
}

SE3 makeSE3(const Quat& q, const Vec3& t) {
  return makeSE3(quatToRotation(quatNormalize(q)), t);
}

SE3 compose(const SE3& a, const SE3& b) {
  return a * b;
}

SE3 inverse(const SE3& T) {
  const Mat3 Rt = T.topLeftCorner<3, 3>().transpose();
  return makeSE3(Rt, -Rt * T.topRightCorner<3, 1>());
}

double rotationAngle(const SE3& T) {
  const double c = std::clamp((T.topLeftCorner<3, 3>().trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

Vec3 rotationVector(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

Mat3 orthonormalize(const Mat3& R) {
  Eigen::JacobiSVD<Mat3> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

SE3 orthonormalize(const SE3& T) {
  return makeSE3(orthonormalize(Mat3(T.topLeftCorner<3, 3>())), T.topRightCorner<3, 1>());
}

double orthonormalityError(const Mat3& R) {
  const double e = (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
  return std::max(e, std::abs(R.determinant() - 1.0));
}

// Tr is inverted as a general matrix: KITTI's Tr is orthonormal only to ~1e-7, and the round trip
// lidar -> camera -> lidar must be exact.
SE3 lidarToCamera(const SE3& T_lidar, const SE3& Tr) {
  return Tr * T_lidar * Tr.inverse();
}

SE3 cameraToLidar(const SE3& T_cam, const SE3& Tr) {
  return Tr.inverse() * T_cam * Tr;
}

SE3 mirrorY(const SE3& T) {
  SE3 M = SE3::Identity();
  M(1, 1) = -1.0;
  return M * T * M;
}

SE3 interpolatePose(const SE3& a, const SE3& b, double w) {
  const Eigen::Quaterniond qa(Mat3(a.topLeftCorner<3, 3>())), qb(Mat3(b.topLeftCorner<3, 3>()));
  const Vec3 t = (1.0 - w) * a.topRightCorner<3, 1>() + w * b.topRightCorner<3, 1>();
  return makeSE3(qa.slerp(w, qb).toRotationMatrix(), t);
}

// A general 4x4 inverse, as the KITTI devkit does: poses read from text are orthonormal only to
// their printed digits (~1e-7), and P_a * relative(P_a, P_b) must give back P_b.
SE3 relative(const SE3& P_a, const SE3& P_b) {
  return P_a.inverse() * P_b;
}

}  // namespace pcl_pwclo
