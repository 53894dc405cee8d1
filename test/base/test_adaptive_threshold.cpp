// The map mode's adaptive threshold (geometric/adaptive_threshold.h): a correction's displacement
// against a point moved by hand, 3 sigma of the recent corrections within its bounds, the window,
// small corrections not counted, bad options refused.
#include <gtest/gtest.h>

#include <cmath>

#include "pcl_pwclo/geometric/adaptive_threshold.h"
#include "pcl_pwclo/util/error.h"

using namespace pcl_pwclo;

namespace {
SE3 motion(double yaw_deg, const Vec3& t) {
  return makeSE3(quatFromAxisAngle(Vec3::UnitZ(), yaw_deg * M_PI / 180.0), t);
}
SE3 shift(double m) {
  return motion(0.0, Vec3(m, 0.0, 0.0));
}
}  // namespace

TEST(AdaptiveThreshold, TheDisplacementBoundsThePointsAtTheRange) {
  const geometric::AdaptiveThreshold a;  // range 50 m
  const SE3 c = motion(1.0, Vec3(0.0, 0.3, 0.4));
  // A point 50 m out across the translation: its rotation moves it by the chord 2 r sin(theta / 2),
  // at right angles to the translation only where they add up; the bound is their sum.
  const Vec3 p(0.0, -50.0, 0.0);
  const double chord = ((c.topLeftCorner<3, 3>() * p) - p).norm();
  EXPECT_NEAR(chord, 2.0 * 50.0 * std::sin(0.5 * M_PI / 180.0), 1e-9);
  EXPECT_NEAR(a.displacement(c), chord + 0.5, 1e-9);
  EXPECT_NEAR(a.displacement(SE3::Identity()), 0.0, 1e-12);
}

TEST(AdaptiveThreshold, ThreeSigmaOfTheRecentCorrectionsWithinItsBounds) {
  geometric::AdaptiveThresholdOptions o;
  o.window = 3;
  geometric::AdaptiveThreshold a(o);
  EXPECT_EQ(a.threshold(), 1.0) << "before any correction: the floor";
  a.update(shift(0.05));  // below min_motion_m: not counted
  EXPECT_EQ(a.threshold(), 1.0);
  for (int i = 0; i < 3; ++i) a.update(shift(1.0));
  EXPECT_NEAR(a.threshold(), 3.0, 1e-12);  // sigma 1 m
  a.update(shift(1.5));                    // the window keeps 1, 1, 1.5: rms sqrt(4.25 / 3)
  EXPECT_NEAR(a.threshold(), 3.0 * std::sqrt(4.25 / 3.0), 1e-12);
  a.update(shift(10.0));
  EXPECT_EQ(a.threshold(), 4.0) << "capped at max_m";
  for (int i = 0; i < 3; ++i) a.update(shift(0.2));
  EXPECT_EQ(a.threshold(), 1.0) << "3 x 0.2 m is below the floor";
  a.clear();
  EXPECT_EQ(a.threshold(), 1.0);
}

TEST(AdaptiveThreshold, BadOptionsAreRefused) {
  auto with = [](auto set) {
    geometric::AdaptiveThresholdOptions o;
    set(o);
    return o;
  };
  EXPECT_THROW(geometric::AdaptiveThreshold(with([](auto& o) { o.min_m = 0.0; })), pcl_pwclo::Error);
  EXPECT_THROW(geometric::AdaptiveThreshold(with([](auto& o) { o.max_m = 0.5; })), pcl_pwclo::Error);
  EXPECT_THROW(geometric::AdaptiveThreshold(with([](auto& o) { o.max_range_m = -1.0; })), pcl_pwclo::Error);
  EXPECT_THROW(geometric::AdaptiveThreshold(with([](auto& o) { o.min_motion_m = std::nan(""); })), pcl_pwclo::Error);
  EXPECT_THROW(geometric::AdaptiveThreshold(with([](auto& o) { o.window = 0; })), pcl_pwclo::Error);
}
