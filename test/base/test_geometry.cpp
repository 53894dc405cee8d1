// Quaternion, rotation and SE(3) helpers against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/util/geometry.h"
#include "pcl_pwclo/util/random.h"
#include "test_util.h"

using namespace pcl_pwclo;

namespace {
constexpr double kPi = 3.14159265358979323846;
const double kS = std::sqrt(0.5);

void expectQuatNear(const Quat& a, const Quat& b, double tol = 1e-12) {
  EXPECT_NEAR((a - b).cwiseAbs().maxCoeff(), 0.0, tol) << "a = " << a.transpose() << "\nb = " << b.transpose();
}

SE3 randomPose(Rng& rng) {
  const Quat q = quatNormalize(Quat(rng.normal(), rng.normal(), rng.normal(), rng.normal()));
  return makeSE3(q, Vec3(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-5, 5)));
}
}  // namespace

TEST(Quaternion, HamiltonProductOfUnitAxes) {
  const Quat i(0, 1, 0, 0), j(0, 0, 1, 0), k(0, 0, 0, 1);
  expectQuatNear(quatMultiply(i, j), k);   // ij = k
  expectQuatNear(quatMultiply(j, i), -k);  // ji = -k
  expectQuatNear(quatMultiply(j, k), i);   // jk = i
  expectQuatNear(quatMultiply(k, i), j);   // ki = j
  expectQuatNear(quatMultiply(i, i), Quat(-1, 0, 0, 0));
  expectQuatNear(quatMultiply(Quat(1, 2, 3, 4), Quat(5, 6, 7, 8)), Quat(-60, 12, 30, 24));
}

TEST(Quaternion, ConjugateInverseNormalize) {
  expectQuatNear(quatConjugate(Quat(1, 2, 3, 4)), Quat(1, -2, -3, -4));
  expectQuatNear(quatMultiply(Quat(1, 2, 3, 4), quatInverse(Quat(1, 2, 3, 4))), quatIdentity());
  expectQuatNear(quatNormalize(Quat(0, 3, 0, 4)), Quat(0, 0.6, 0, 0.8));
  EXPECT_PWCLO_ERROR(quatNormalize(Quat(0, 0, 0, 0)), "cannot normalise");
  EXPECT_PWCLO_ERROR(quatNormalize(Quat(NAN, 0, 0, 1)), "cannot normalise");
}

TEST(Quaternion, RotationOfAPointMatchesHandComputed) {
  const Quat qz90(kS, 0, 0, kS);  // 90 deg about z
  const Vec3 p = quatRotate(qz90, Vec3(1, 0, 0));
  EXPECT_NEAR((p - Vec3(0, 1, 0)).norm(), 0.0, 1e-15);
  const Quat qx90 = quatFromAxisAngle(Vec3::UnitX(), kPi / 2);
  EXPECT_NEAR((quatRotate(qx90, Vec3(0, 1, 0)) - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
  // Rotating by a product applies the right factor first: qz90 * qx90 sends y -> z -> z.
  EXPECT_NEAR((quatRotate(quatMultiply(qz90, qx90), Vec3(0, 1, 0)) - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
  // ... and qx90 * qz90 sends x -> y -> z.
  EXPECT_NEAR((quatRotate(quatMultiply(qx90, qz90), Vec3(1, 0, 0)) - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
}

TEST(Quaternion, RotationMatrixHandComputed) {
  Mat3 Rz;
  Rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_NEAR((quatToRotation(Quat(kS, 0, 0, kS)) - Rz).norm(), 0.0, 1e-15);
  expectQuatNear(rotationToQuat(Rz), Quat(kS, 0, 0, kS));
  // 180 deg about x: the trace branch is not the largest; Shepperd must still be exact.
  Mat3 Rx180 = Vec3(1, -1, -1).asDiagonal();
  expectQuatNear(rotationToQuat(Rx180), Quat(0, 1, 0, 0));
}

TEST(Quaternion, MatrixRoundTripsAndProductMatchesMatrixProduct) {
  Rng rng(7);
  for (int n = 0; n < 1000; ++n) {
    Quat a = quatNormalize(Quat(rng.normal(), rng.normal(), rng.normal(), rng.normal()));
    Quat b = quatNormalize(Quat(rng.normal(), rng.normal(), rng.normal(), rng.normal()));
    if (a[0] < 0) a = -a;
    const Quat back = rotationToQuat(quatToRotation(a));
    expectQuatNear(back, a, 1e-12);
    const Mat3 Rab = quatToRotation(quatMultiply(a, b));
    EXPECT_NEAR((Rab - quatToRotation(a) * quatToRotation(b)).norm(), 0.0, 1e-12);
    const Vec3 p(rng.normal(), rng.normal(), rng.normal());
    EXPECT_NEAR((quatRotate(a, p) - quatToRotation(a) * p).norm(), 0.0, 1e-12);
  }
}

TEST(SE3Test, ComposeAndInverse) {
  const SE3 A = makeSE3(Quat(kS, 0, 0, kS), Vec3(1, 2, 3));
  const SE3 B = makeSE3(quatIdentity(), Vec3(1, 0, 0));
  // A * B: move 1 m along x first, then rotate 90 deg about z and add (1, 2, 3): t = (1, 3, 3).
  EXPECT_NEAR((compose(A, B).topRightCorner<3, 1>() - Vec3(1, 3, 3)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((compose(A, inverse(A)) - SE3::Identity()).norm(), 0.0, 1e-14);
  EXPECT_NEAR((inverse(A).topRightCorner<3, 1>() - Vec3(-2, 1, -3)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(rotationAngle(A), kPi / 2, 1e-15);
  Rng rng(3);
  for (int n = 0; n < 100; ++n) {
    const SE3 T = randomPose(rng);
    EXPECT_NEAR((inverse(T) - T.inverse()).norm(), 0.0, 1e-12);
    EXPECT_NEAR((relative(T, T) - SE3::Identity()).norm(), 0.0, 1e-12);
  }
}

TEST(SE3Test, Orthonormalize) {
  Mat3 R = quatToRotation(quatNormalize(Quat(0.9, 0.1, -0.2, 0.3)));
  Mat3 noisy = R;
  noisy(0, 1) += 1e-4;
  noisy(2, 2) -= 2e-4;
  EXPECT_GT(orthonormalityError(noisy), 1e-5);
  const Mat3 fixed = orthonormalize(noisy);
  EXPECT_LT(orthonormalityError(fixed), 1e-14);
  EXPECT_LT((fixed - R).norm(), 3e-4);
  // A reflection is mapped to a proper rotation.
  EXPECT_NEAR(orthonormalize(Mat3(Vec3(1, 1, -1).asDiagonal())).determinant(), 1.0, 1e-14);
  SE3 T = makeSE3(noisy, Vec3(1, 2, 3));
  T(3, 0) = 0.5;
  const SE3 Tf = orthonormalize(T);
  EXPECT_TRUE(Tf.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)));
  EXPECT_TRUE((Tf.topRightCorner<3, 1>().isApprox(Vec3(1, 2, 3))));
}

// mirrorY: the transform of the mirrored clouds (y -> -y). Reference: mirror the points by hand.
TEST(SE3Test, MirrorYMapsMirroredPointsAsTheTransformMapsThePoints) {
  const SE3 T = makeSE3(quatNormalize(Quat(0.9, 0.1, -0.2, 0.3)), Vec3(1.5, -0.4, 0.2));
  const SE3 Tm = mirrorY(T);
  const auto mirror = [](const Vec3& p) { return Vec3(p.x(), -p.y(), p.z()); };
  for (const Vec3& p : {Vec3(3.0, 1.0, -0.5), Vec3(-2.0, 4.0, 1.0), Vec3(0.0, -7.0, 2.5)}) {
    const Vec3 Tp = T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>();
    const Vec3 Tmp = Tm.topLeftCorner<3, 3>() * mirror(p) + Tm.topRightCorner<3, 1>();
    EXPECT_LT((Tmp - mirror(Tp)).norm(), 1e-12);
  }
  const double det = Tm.topLeftCorner<3, 3>().determinant();
  EXPECT_NEAR(det, 1.0, 1e-12);                // still a proper rotation
  EXPECT_LT((mirrorY(Tm) - T).norm(), 1e-12);  // an involution
  // A yaw of +2 degrees becomes one of -2 degrees; the y translation changes sign.
  const SE3 yaw = makeSE3(quatFromAxisAngle(Vec3::UnitZ(), 2.0 * M_PI / 180), Vec3(1.0, 0.3, 0.0));
  const SE3 expected = makeSE3(quatFromAxisAngle(Vec3::UnitZ(), -2.0 * M_PI / 180), Vec3(1.0, -0.3, 0.0));
  EXPECT_LT((mirrorY(yaw) - expected).norm(), 1e-12);
}

// rotationVector is the log map: axis x angle for a rotation built from them, zero for the
// identity, and the angle of rotationAngle.
TEST(SE3Test, RotationVectorIsAxisTimesAngle) {
  const Vec3 axis = Vec3(1.0, -2.0, 0.5).normalized();
  for (double angle : {1e-4, 0.3, 2.5}) {
    const Mat3 R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    EXPECT_NEAR((rotationVector(R) - angle * axis).norm(), 0.0, 1e-12) << angle;
    EXPECT_NEAR(rotationVector(R).norm(), rotationAngle(makeSE3(R, Vec3::Zero())), 1e-9) << angle;
  }
  EXPECT_EQ(rotationVector(Mat3::Identity()), Vec3::Zero());
}

// interpolatePose at 1/2 (the midpoint of mirror averaging) against Eigen's slerp, for quaternions
// given with either sign.
TEST(SE3Test, InterpolatePoseAtOneHalfIsTheSlerpMidpointAndTheMeanTranslation) {
  const Quat qa = quatNormalize(Quat(0.95, 0.05, -0.1, 0.2));
  const Quat qb = quatNormalize(Quat(0.9, -0.1, 0.15, 0.3));
  const SE3 a = makeSE3(qa, Vec3(1.0, 2.0, 3.0));
  const SE3 b = makeSE3(Quat(-qb), Vec3(3.0, 0.0, -1.0));  // -qb: the same rotation
  const Eigen::Quaterniond ea(qa(0), qa(1), qa(2), qa(3)), eb(qb(0), qb(1), qb(2), qb(3));
  const Mat3 reference = ea.slerp(0.5, eb).toRotationMatrix();
  const SE3 m = interpolatePose(a, b, 0.5);
  EXPECT_LT((m.topLeftCorner<3, 3>() - reference).norm(), 1e-12);
  EXPECT_LT((m.topRightCorner<3, 1>() - Vec3(2.0, 1.0, 1.0)).norm(), 1e-12);
  EXPECT_LT((interpolatePose(a, a, 0.5) - a).norm(), 1e-12);
  EXPECT_LT((interpolatePose(a, b, 0.5) - interpolatePose(b, a, 0.5)).norm(), 1e-12);
}

TEST(Frames, LidarCameraRoundTripWithKittiTr) {
  const SE3 Tr = kittiSequence00Calibration().Tr;
  Rng rng(11);
  for (int n = 0; n < 100; ++n) {
    const SE3 T = randomPose(rng);
    EXPECT_NEAR((cameraToLidar(lidarToCamera(T, Tr), Tr) - T).norm(), 0.0, 1e-11);
    EXPECT_NEAR((lidarToCamera(cameraToLidar(T, Tr), Tr) - T).norm(), 0.0, 1e-11);
  }
  // Moving 1 m forward in the LiDAR frame (x) is moving ~1 m forward in the camera frame (z).
  const SE3 fwd = makeSE3(quatIdentity(), Vec3(1, 0, 0));
  const Vec3 t_cam = lidarToCamera(fwd, Tr).topRightCorner<3, 1>();
  EXPECT_NEAR(t_cam.z(), 1.0, 1e-4);
  EXPECT_NEAR(t_cam.x(), 0.0, 1e-3);
  // A left turn (yaw +10 deg about lidar z, up) is a rotation about camera -y (down).
  const SE3 yaw = makeSE3(quatFromAxisAngle(Vec3::UnitZ(), 10.0 * kPi / 180), Vec3::Zero());
  const Quat q_cam = rotationToQuat(lidarToCamera(yaw, Tr).topLeftCorner<3, 3>());
  EXPECT_NEAR(q_cam[2], -std::sin(5.0 * kPi / 180), 2e-4);
}

TEST(RngTest, DeterministicAndInRange) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const auto x = a.bits();
    EXPECT_EQ(x, b.bits());
    differs |= (x != c.bits());
  }
  EXPECT_TRUE(differs);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < 100000; ++i) {
    const auto k = a.below(7);
    ASSERT_LT(k, 7u);
    const double z = a.normal();
    sum += z;
    sum2 += z * z;
  }
  EXPECT_NEAR(sum / 1e5, 0.0, 0.02);
  EXPECT_NEAR(sum2 / 1e5, 1.0, 0.02);
  // The first raw value of mt19937_64 seeded with 5489 is fixed by the C++ standard.
  Rng std_seed(5489);
  std_seed.engine().discard(9999);
  EXPECT_EQ(std_seed.bits(), 9981545732273789042ULL);
}
