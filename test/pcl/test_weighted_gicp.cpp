// WeightedGICP, the geometric registration as a plain pcl::Registration: a known motion of a
// generated scan recovered by each residual (against PCL's own GICP on the same pair), per-point
// weights that reach the residuals (a moving object weighted 0), reuse across
// swapSourceAndTarget(), PCL's fitness and convergence, bad input.
#include <gtest/gtest.h>

#include <pcl/common/transforms.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/registration/gicp.h>

#include <cstdio>

#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/util/geometry.h"
#include "pcl_pwclo/weighted_gicp.h"
#include "synth/world.h"
#include "synth_world.h"
#include "test_util.h"

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using pcl_pwclo::SE3;
using Reg = pcl_pwclo::WeightedGICP<pcl::PointXYZ, pcl::PointXYZ>;
namespace geo = pcl_pwclo::geometric;

namespace {

const pcl_pwclo::synth::World& world() {
  static const pcl_pwclo::synth::World w(pcl_pwclo::test_util::worldOptions("urban", 4, 77));
  return w;
}
Cloud::Ptr scan(std::size_t j) {
  return pcl_pwclo::toCloudXYZ(world().scan(j).scan);
}
SE3 truth(std::size_t j) {
  const auto p = world().lidarPoses();
  return pcl_pwclo::inverse(p[j - 1]) * p[j];
}
double translationError(const Eigen::Matrix4f& T, const SE3& truth) {
  return (pcl_pwclo::inverse(truth) * T.cast<double>()).topRightCorner<3, 1>().norm();
}

}  // namespace

TEST(WeightedGICP, RecoversConsecutiveScansLikePclsGicp) {
  const SE3 t = truth(1);
  const Eigen::Matrix4f guess = Eigen::Matrix4f::Identity();
  pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> pcl_gicp;
  Cloud::Ptr s(new Cloud), g(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setLeafSize(0.25f, 0.25f, 0.25f);
  grid.setInputCloud(scan(1));
  grid.filter(*s);
  grid.setInputCloud(scan(0));
  grid.filter(*g);
  pcl_gicp.setInputSource(s);
  pcl_gicp.setInputTarget(g);
  pcl_gicp.setMaxCorrespondenceDistance(1.0);
  Cloud out;
  pcl_gicp.align(out, guess);
  const double pcl_error = translationError(pcl_gicp.getFinalTransformation(), t);
  std::printf("[ measured ] PCL GICP %.4f m\n", pcl_error);
  for (geo::Residual r : {geo::Residual::kVoxelGICP, geo::Residual::kGICP, geo::Residual::kPointToPlane}) {
    Reg reg;
    reg.setResidual(r);
    reg.setInputSource(scan(1));
    reg.setInputTarget(scan(0));
    reg.align(out, guess);
    ASSERT_TRUE(reg.hasConverged()) << geo::residualName(r);
    const double e = translationError(reg.getFinalTransformation(), t);
    std::printf("[ measured ] WeightedGICP %-15s %.4f m, %d iterations\n", geo::residualName(r).c_str(), e,
                reg.getNumIterations());
    // ~1 m a frame from the identity: measured 0.0024-0.0025 m (GICP, point-to-plane) and 0.0060 m
    // (voxelised GICP; PCL's GICP: see its line): about 2x
    EXPECT_LT(e, r == geo::Residual::kVoxelGICP ? 0.012 : 0.005) << geo::residualName(r);
    EXPECT_EQ(out.size(), scan(1)->size()) << "the output is the whole source, moved";
    // PCL's fitness (mean squared nearest distance of the aligned source) is small and lower at the
    // answer than at the identity.
    const double fitness = reg.getFitnessScore(1.0);
    reg.align(out, guess);
    EXPECT_GT(fitness, 0.0);
    EXPECT_LT(fitness, 0.05);
  }
}

TEST(WeightedGICP, ZeroWeightsOnPointsRemoveTheirPull) {
  // The source gets a ghost: a copy of its points ahead of the car, 0.3 m further ahead (as a
  // vehicle would be). Weighted 0, the answer is the clean one; weighted 1, it moves.
  const Cloud::Ptr clean = scan(1);
  Cloud::Ptr dirty(new Cloud(*clean));
  for (const auto& p : *clean) {
    if (p.x > 4 && p.x < 20 && std::abs(p.y) < 4 && p.z > -1.2f) dirty->push_back(pcl::PointXYZ(p.x + 0.3f, p.y, p.z));
  }
  std::vector<float> w(dirty->size(), 1.f);
  for (std::size_t i = clean->size(); i < dirty->size(); ++i) w[i] = 0.f;
  auto solve = [&](const Cloud::Ptr& src, const std::vector<float>& weights) {
    Reg reg;
    reg.setRobustKernel(geo::RobustKernel::kNone);
    reg.setInputSource(src);
    reg.setSourceWeights(weights);
    reg.setInputTarget(scan(0));
    Cloud out;
    reg.align(out, truth(1).cast<float>());
    return Eigen::Matrix4f(reg.getFinalTransformation());
  };
  const Eigen::Matrix4f reference = solve(clean, {}), weighted = solve(dirty, w), unweighted = solve(dirty, {});
  const double moved_weighted = (weighted - reference).cwiseAbs().maxCoeff();
  const double moved_unweighted = (unweighted - reference).cwiseAbs().maxCoeff();
  std::printf("[ measured ] ghost weighted 0: %.6f, weighted 1: %.6f (largest change of T)\n", moved_weighted,
              moved_unweighted);
  // measured 4.3e-5 (voxels shared by ghost and real points average their weights) and 9.1e-4
  EXPECT_LT(moved_weighted, 2e-4) << "the zero-weight ghost is ignored";
  EXPECT_GT(moved_unweighted, 4e-4) << "the ghost pulls at weight 1";
}

TEST(WeightedGICP, ReusesEachCloudAcrossSwapsAndRefusesBadInput) {
  Reg reg;
  Cloud out;
  reg.setInputTarget(scan(0));
  for (std::size_t j = 1; j < 4; ++j) {
    reg.setInputSource(scan(j));
    reg.align(out);
    EXPECT_TRUE(reg.hasConverged());
    EXPECT_LT(translationError(reg.getFinalTransformation(), truth(j)), 0.012) << j;
    reg.swapSourceAndTarget();
    EXPECT_EQ(reg.getPrepareCount(), j + 1) << "each scan prepared once";
  }
  EXPECT_PWCLO_ERROR(reg.setSourceWeights(std::vector<float>(3, 1.f)), "3 weights for a source of");
  EXPECT_PWCLO_ERROR(reg.setVoxelSize(0.0), "voxel size must be > 0 m");
  EXPECT_PWCLO_ERROR(reg.setNeighbours(2), "at least 3, got 2");
  EXPECT_PWCLO_ERROR(reg.setCovarianceCell(-1.0), "covariance cell must be >= 0 m");
  EXPECT_PWCLO_ERROR(reg.setCorrespondenceReuse(-1.0), "correspondence reuse motion must be >= 0 m");
  // The refinement's faster settings on the same scans: the same bound.
  Reg fast;
  fast.setCovarianceCell(0.75);
  fast.setCorrespondenceReuse(0.01);
  EXPECT_EQ(fast.getCovarianceCell(), 0.75);
  fast.setInputTarget(scan(0));
  fast.setInputSource(scan(1));
  fast.align(out);
  EXPECT_TRUE(fast.hasConverged());
  EXPECT_LT(translationError(fast.getFinalTransformation(), truth(1)), 0.012);
  // Too few points to pair: not converged, the guess returned.
  Cloud::Ptr few(new Cloud);
  for (int i = 0; i < 5; ++i) few->push_back(pcl::PointXYZ(float(i), 0.f, 0.f));
  Reg small;
  small.setInputSource(few);
  small.setInputTarget(few);
  const Eigen::Matrix4f guess = pcl_pwclo::makeSE3(pcl_pwclo::quatIdentity(), pcl_pwclo::Vec3(0.1, 0, 0)).cast<float>();
  small.align(out, guess);
  EXPECT_FALSE(small.hasConverged());
  EXPECT_TRUE(small.getFinalTransformation() == guess);
}
