// The local map of scan-to-map odometry (geometric/local_map.h): bounded per voxel and by radius,
// the weight gate, covariances turned into the map frame, and bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

#include "pcl_pwclo/geometric/local_map.h"
#include "pcl_pwclo/util/error.h"
#include "test_util.h"

namespace geo = pcl_pwclo::geometric;
using pcl_pwclo::Points;
using pcl_pwclo::SE3;

namespace {

/// A 10 m x 10 m floor with a point every 0.1 m, prepared on 0.1 m voxels (one point each).
const geo::ScanGeometry& floorScan() {
  static const geo::ScanGeometry g = [] {
    Points p(100 * 100, 3);
    for (int i = 0; i < 100; ++i)
      for (int j = 0; j < 100; ++j) p.row(i * 100 + j) << 0.1f * float(i) + 0.05f, 0.1f * float(j) + 0.05f, 0.f;
    return geo::ScanGeometry(p, geo::GeometryOptions{0.1, 10});
  }();
  return g;
}

/// The map's defaults with 2 points a voxel (the counts below are worked out for it).
geo::LocalMapOptions twoAVoxel() {
  geo::LocalMapOptions o;
  o.points_per_voxel = 2;
  return o;
}

SE3 translation(double x, double y = 0.0) {
  SE3 T = SE3::Identity();
  T(0, 3) = x;
  T(1, 3) = y;
  return T;
}

}  // namespace

// 0.5 m voxels on a floor of 0.1 m spacing: 20 x 20 voxels of 25 points, at most 2 kept a voxel,
// no two closer than 0.2 m; the same scan again adds nothing (each point replaces one kept), and
// the floor seen again 3 cm higher replaces every point: the newest observation wins.
TEST(LocalMap, AtMostThePointsPerVoxelAndTheNewestObservationWins) {
  geo::LocalMap map(twoAVoxel());
  map.insert(floorScan(), SE3::Identity());
  EXPECT_EQ(map.size(), 20u * 20u * 2u);
  map.insert(floorScan(), SE3::Identity());
  EXPECT_EQ(map.size(), 800u);
  const geo::ScanGeometry& g = map.geometry();
  EXPECT_EQ(g.size(), 800u);
  for (Eigen::Index i = 0; i < g.points().rows(); ++i) EXPECT_EQ(g.points()(i, 2), 0.f);
  EXPECT_EQ(g.covariances().size(), 800u);
  SE3 up = SE3::Identity();
  up(2, 3) = 0.03;
  map.insert(floorScan(), up);
  EXPECT_EQ(map.size(), 800u);
  const geo::ScanGeometry& h = map.geometry();
  for (Eigen::Index i = 0; i < h.points().rows(); ++i) EXPECT_NEAR(h.points()(i, 2), 0.03f, 1e-6f) << i;
}

// Weights below the gate stay out: the floor's half x < 5 m weighted 0.
TEST(LocalMap, PointsBelowTheInsertionWeightStayOut) {
  geo::LocalMap map(twoAVoxel());
  std::vector<float> w(floorScan().size());
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = floorScan().points()(Eigen::Index(i), 0) < 5.f ? 0.f : 0.9f;
  map.insert(floorScan(), SE3::Identity(), w, 0.5f);
  EXPECT_EQ(map.size(), 400u);
  const Points& p = map.geometry().points();
  for (Eigen::Index i = 0; i < p.rows(); ++i) EXPECT_GE(p(i, 0), 5.f);
  EXPECT_PWCLO_ERROR(map.insert(floorScan(), SE3::Identity(), std::vector<float>(3, 1.f)), "3 weights for a scan of");
}

// The pose places points and turns covariances and normals: a floor turned 90 deg about x
// becomes a wall, its normal along y.
TEST(LocalMap, ThePosePlacesPointsAndTurnsCovariances) {
  geo::LocalMap map;
  SE3 T = SE3::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T(2, 3) = 1.0;
  map.insert(floorScan(), T);
  const geo::ScanGeometry& g = map.geometry();
  for (std::size_t i = 0; i < g.size(); i += 37) {
    EXPECT_NEAR(g.points()(Eigen::Index(i), 1), 0.f, 1e-5f);
    EXPECT_GE(g.points()(Eigen::Index(i), 2), 1.f - 1e-5f) << "lifted by 1 m";
    EXPECT_GT(std::abs(g.normals()[i].y()), 0.99);
    EXPECT_LT(g.covariances()[i](1, 1), 0.01) << "thin along the wall's normal";
    EXPECT_GT(g.covariances()[i](2, 2), 0.99) << "wide along the wall";
  }
}

// Only voxels within the radius of the last insertion's sensor position stay: over a long
// drive the map holds the last stretch only, so its size stops growing.
TEST(LocalMap, TheRadiusBoundsTheMapOverALongSequence) {
  geo::LocalMapOptions o = twoAVoxel();
  o.radius_m = 20.0;
  geo::LocalMap map(o);
  std::size_t at_50 = 0;
  for (int k = 0; k < 200; ++k) {
    map.insert(floorScan(), translation(2.0 * k));  // a 10 m floor every 2 m along x
    if (k == 50) at_50 = map.size();
  }
  // Voxels reach 20 m back (plus the floor's 10 m ahead): about 30 m x 10 m of floor, 2 a voxel.
  EXPECT_NEAR(double(map.size()), double(at_50), 0.05 * double(at_50)) << "the same stretch of floor";
  EXPECT_LE(map.size(), std::size_t(31 * 2 * 20 * 2));
  const Points& p = map.geometry().points();
  for (Eigen::Index i = 0; i < p.rows(); ++i) EXPECT_GE(p(i, 0), 2.0 * 199 - 21.0);
}

TEST(LocalMap, BadOptionsAndAnEmptyMap) {
  auto bad = [](auto change, const char* message) {
    geo::LocalMapOptions o;
    change(o);
    EXPECT_PWCLO_ERROR(geo::LocalMap{o}, message);
  };
  bad([](geo::LocalMapOptions& o) { o.voxel_m = 0; }, "voxel must be > 0 m");
  bad([](geo::LocalMapOptions& o) { o.points_per_voxel = 0; }, "points per voxel must be at least 1, got 0");
  bad([](geo::LocalMapOptions& o) { o.min_spacing_m = -1; }, "minimum spacing must be >= 0 m");
  bad([](geo::LocalMapOptions& o) { o.radius_m = NAN; }, "radius must be > 0 m");
  geo::LocalMap map;
  EXPECT_TRUE(map.empty());
  EXPECT_PWCLO_ERROR(map.geometry(), "the map is empty; insert a scan first");
  map.insert(floorScan(), SE3::Identity());
  map.clear();
  EXPECT_EQ(map.size(), 0u);
  Points one(1, 3);
  one << 0.f, 0.f, 0.f;
  const geo::ScanGeometry far(Points(one), geo::GeometryOptions{});
  EXPECT_PWCLO_ERROR(map.insert(far, translation(1e7)), "more than 2^20 voxels");
  EXPECT_PWCLO_ERROR(geo::ScanGeometry(Points(one), geo::Covariances{}, geo::Normals{}, geo::GeometryOptions{}),
                     "1 points with 0 covariances");
}
