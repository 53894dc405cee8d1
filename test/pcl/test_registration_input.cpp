// What PWCLORegistration registers of its input, as a PCL user's sensor data probes it:
// setIndices() (PCL's source selection), the minimum range that drops the (0, 0, 0) written for
// beams without a return, organized clouds with NaN holes, and align()'s output keeping the
// input's shape. Each answer is checked against the same registration on the cleaned cloud built
// by hand (the same points in the same order give the same sampling, so the same answer to the bit).
#include <gtest/gtest.h>

#include <pcl/filters/extract_indices.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/registration.h"
#include "pcl_pwclo/util/error.h"
#include "synth_world.h"
#include "test_util.h"

using namespace pcl_pwclo;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Reg = PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ>;

namespace {

/// Two consecutive generated urban scans (source 1, target 0) and the source-to-target truth.
struct Pair {
  Cloud::Ptr source, target;
  Eigen::Matrix4f truth;
};

const Pair& urbanPair() {
  static const Pair pair = [] {
    auto o = pcl_pwclo::test_util::worldOptions("urban", 2, 71);
    o.moving_objects = false;
    const pcl_pwclo::synth::World world(o);
    const auto poses = world.lidarPoses();
    Pair p;
    p.target = toCloudXYZ(world.scan(0).scan);
    p.source = toCloudXYZ(world.scan(1).scan);
    p.truth = (pcl_pwclo::inverse(poses[0]) * poses[1]).cast<float>();
    return p;
  }();
  return pair;
}

Eigen::Matrix4f align(Reg& reg, const Cloud::Ptr& source, const Cloud::Ptr& target, Cloud* out = nullptr) {
  reg.setInputSource(source);
  reg.setInputTarget(target);
  Cloud local;
  reg.align(out ? *out : local);
  EXPECT_TRUE(reg.hasConverged());
  return reg.getFinalTransformation();
}

double translationDifference(const Eigen::Matrix4f& a, const Eigen::Matrix4f& b) {
  return double((a.topRightCorner<3, 1>() - b.topRightCorner<3, 1>()).norm());
}

}  // namespace

// A false wall in the source that the indices leave out: with setIndices() the network and the
// refinement see exactly the indexed points, the answer of the cloud cut to them by
// pcl::ExtractIndices (the points PCL's pipelines hand on). PCL 1.13's IterativeClosestPoint itself
// does not apply setIndices() to its correspondences (the same transform with and without), so the
// reference is the extracted cloud, not ICP's answer.
TEST(RegistrationInput, SetIndicesRegistersOnlyTheIndexedPoints) {
  const Pair& p = urbanPair();
  Cloud::Ptr walled(new Cloud(*p.source));
  pcl::IndicesPtr indices(new pcl::Indices(p.source->size()));
  std::iota(indices->begin(), indices->end(), 0);
  for (int i = 0; i < 4000; ++i) {  // a wall 6 m ahead across the road, 8 m wide, 3 m high
    walled->push_back(pcl::PointXYZ(6.0f, -4.0f + 8.0f * float(i % 80) / 80.f, -1.0f + 3.0f * float(i / 80) / 50.f));
  }
  Cloud::Ptr extracted(new Cloud);
  pcl::ExtractIndices<pcl::PointXYZ> extract;
  extract.setInputCloud(walled);
  extract.setIndices(indices);
  extract.filter(*extracted);
  ASSERT_EQ(extracted->size(), p.source->size());

  for (Refinement r : {Refinement::kNone, Refinement::kGICP}) {
    SCOPED_TRACE(refinementName(r));
    Reg reference, indexed, whole;
    for (Reg* reg : {&reference, &indexed, &whole}) reg->setRefinement(r);
    const Eigen::Matrix4f expected = align(reference, extracted, p.target);
    indexed.setIndices(indices);
    Cloud out;
    const Eigen::Matrix4f got = align(indexed, walled, p.target, &out);
    EXPECT_EQ(got, expected) << "the indexed points only, in their order";
    EXPECT_EQ(out.size(), walled->size()) << "the output is the whole source transformed, as ICP's";
    // Without the indices the wall is registered too, and the answer moves: measured 0.0048 m for
    // the network alone, 0.00015 m with the refinement (its robust kernel discounts the wall).
    const Eigen::Matrix4f with_wall = align(whole, walled, p.target);
    if (r == Refinement::kNone) EXPECT_GT(translationDifference(with_wall, expected), 0.002);
  }
  // An index outside the cloud is refused by name.
  Reg bad;
  pcl::IndicesPtr outside(new pcl::Indices{0, 1, int(p.source->size()) + 5});
  bad.setInputSource(p.source);
  bad.setInputTarget(p.target);
  bad.setIndices(outside);
  Cloud out;
  EXPECT_PWCLO_ERROR(bad.align(out), "index " + std::to_string(p.source->size() + 5) +
                                         " of setIndices() is outside the source cloud of " +
                                         std::to_string(p.source->size()) + " points");
}

// The indices select source points: after swapSourceAndTarget() the old indexed source is the new
// target, which is the whole cloud, as a fresh object's would be.
TEST(RegistrationInput, AnIndexedSourceSwappedIsAWholeTarget) {
  const Pair& p = urbanPair();
  pcl::IndicesPtr half(new pcl::Indices);
  for (int i = 0; i < int(p.source->size()); i += 2) half->push_back(i);
  Reg reg;
  reg.setRefinement(Refinement::kNone);
  reg.setIndices(half);
  align(reg, p.source, p.target);
  reg.swapSourceAndTarget();  // source: the old target (all of it), target: the old source
  reg.setIndices(pcl::IndicesPtr());
  Cloud out;
  reg.align(out);
  Reg fresh;
  fresh.setRefinement(Refinement::kNone);
  EXPECT_EQ(reg.getFinalTransformation(), align(fresh, p.target, p.source));
}

// An Ouster-style organized cloud: a 1024-wide grid whose beams without a return hold (0, 0, 0)
// (30,000 of them) or NaN. By default (a 1 m minimum range) it registers exactly as the cleaned
// cloud of its real returns; align()'s output keeps the grid and its NaN holes. With the minimum
// range off the zeros reach the network and move its answer.
TEST(RegistrationInput, AnOrganizedCloudWithZeroAndNanReturnsRegistersAsItsCleanedCopy) {
  const Pair& p = urbanPair();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::size_t zeros = 30000, holes = 5000;
  const std::size_t width = 1024;
  const std::size_t total = p.source->size() + zeros + holes;
  const std::size_t height = (total + width - 1) / width;
  Cloud::Ptr organized(new Cloud(width, height));
  organized->is_dense = false;
  // Each cell's kind (0 a return, 1 a zero, 2 a hole; the padding holes too), shuffled along the
  // grid; the returns keep their order.
  std::vector<int> kind(organized->size(), 2);
  std::fill(kind.begin(), kind.begin() + std::ptrdiff_t(p.source->size()), 0);
  std::fill(kind.begin() + std::ptrdiff_t(p.source->size()), kind.begin() + std::ptrdiff_t(p.source->size() + zeros),
            1);
  std::shuffle(kind.begin(), kind.end(), std::mt19937(3));
  std::size_t real = 0;
  for (std::size_t i = 0; i < organized->size(); ++i) {
    (*organized)[i] = kind[i] == 0   ? (*p.source)[real++]
                      : kind[i] == 1 ? pcl::PointXYZ(0.f, 0.f, 0.f)
                                     : pcl::PointXYZ(nan, nan, nan);
  }
  ASSERT_EQ(real, p.source->size());
  for (Refinement r : {Refinement::kNone, Refinement::kGICP}) {
    SCOPED_TRACE(refinementName(r));
    Reg clean, dirty, unfiltered;
    for (Reg* reg : {&clean, &dirty, &unfiltered}) reg->setRefinement(r);
    EXPECT_EQ(dirty.getMinimumRange(), Reg::kDefaultMinimumRangeM);
    const Eigen::Matrix4f expected = align(clean, p.source, p.target);
    Cloud out;
    EXPECT_EQ(align(dirty, organized, p.target, &out), expected);
    ASSERT_EQ(out.width, width);
    ASSERT_EQ(out.height, height);
    EXPECT_FALSE(out.is_dense);
    std::size_t out_nan = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      const bool was_nan = !std::isfinite((*organized)[i].x);
      EXPECT_EQ(!std::isfinite(out[i].x), was_nan) << i;
      out_nan += was_nan ? 1 : 0;
      if (!was_nan) {
        const Eigen::Vector3f moved =
            expected.topLeftCorner<3, 3>() * (*organized)[i].getVector3fMap() + expected.topRightCorner<3, 1>();
        EXPECT_LT((out[i].getVector3fMap() - moved).norm(), 1e-4f) << i;
      }
    }
    EXPECT_EQ(out_nan, organized->size() - real - zeros);
    if (r == Refinement::kNone) {
      unfiltered.setMinimumRange(0.0);
      EXPECT_GT(translationDifference(align(unfiltered, organized, p.target), expected), 0.005)
          << "30,000 zeros among 120,000 points: measured 0.023 m for the network alone";
    }
  }
}

TEST(RegistrationInput, MinimumRangeOptions) {
  Reg reg;
  EXPECT_PWCLO_ERROR(reg.setMinimumRange(-1.0), "range must be >= 0 m, got -1");
  EXPECT_PWCLO_ERROR(reg.setMinimumRange(std::numeric_limits<double>::quiet_NaN()), "range must be >= 0 m");
  reg.setMinimumRange(2.5);
  EXPECT_EQ(reg.getMinimumRange(), 2.5);
  // A cloud wholly inside the range: align() names the cloud and the option.
  Cloud::Ptr near(new Cloud);
  for (int i = 0; i < 500; ++i) near->push_back(pcl::PointXYZ(0.01f * float(i % 10), 0.5f, 0.2f));
  reg.setInputSource(near);
  reg.setInputTarget(urbanPair().target);
  Cloud out;
  EXPECT_PWCLO_ERROR(reg.align(out),
                     "PWCLORegistration source: no usable point (500 points; none finite and at "
                     "least 2.500000 m from the sensor); lower setMinimumRange()");
  // Lowering it makes the same clouds usable without setting them again.
  reg.setRefinement(Refinement::kNone);
  reg.setMinimumRange(0.0);
  EXPECT_NO_THROW(reg.align(out));
}
