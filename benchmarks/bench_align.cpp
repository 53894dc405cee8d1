// Single-pair alignment for every method (PWCLO-Net, PCL's ICP point-to-point, point-to-plane, GICP
// and NDT; Google Benchmark), in fast_gicp's three modes:
//   cold      a fresh registration object per pair (model load excluded: shared, loaded once)
//   repeated  the same object, both inputs set again each time (every cloud re-processed)
//   reuse     the same object, inputs set once (PWCLO: both pyramids cached; PCL: target tree kept)
// Data: two consecutive scans of $PWCLO_BENCH_DATA (KITTI layout, sequence 00), or a sequence that
// pwclo_synth writes to /tmp/pwclo_bench_data. The PWCLO model: $PWCLO_MODEL or the shipped one.
//   build/benchmarks/bench_align --benchmark_min_time=2
#include <benchmark/benchmark.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/ndt.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/odometry/pcl_baselines.h"
#include "pcl_pwclo/registration.h"

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

using NormalCloud = pcl::PointCloud<pcl::PointNormal>;

struct Pair {
  Cloud::Ptr source, target, source_ds, target_ds;
  NormalCloud::Ptr source_normals, target_normals;  // of the downsampled pair, for point-to-plane
};

const Pair& pair() {
  static const Pair p = [] {
    std::string root = std::getenv("PWCLO_BENCH_DATA") ? std::getenv("PWCLO_BENCH_DATA") : "/tmp/pwclo_bench_data";
    if (!std::filesystem::exists(pcl_pwclo::kittiScanPath(root, "00", 1))) {
      const std::string cmd =
          std::string(PWCLO_TOOLS_DIR) + "/pwclo_synth --out " + root + " --frames 2 --seed 7 --quiet --overwrite";
      if (std::system(cmd.c_str()) != 0) std::abort();
    }
    Pair q;
    q.target = pcl_pwclo::loadCloudXYZ(pcl_pwclo::kittiScanPath(root, "00", 0));
    q.source = pcl_pwclo::loadCloudXYZ(pcl_pwclo::kittiScanPath(root, "00", 1));
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setLeafSize(0.25f, 0.25f, 0.25f);
    q.source_ds.reset(new Cloud);
    q.target_ds.reset(new Cloud);
    grid.setInputCloud(q.source);
    grid.filter(*q.source_ds);
    grid.setInputCloud(q.target);
    grid.filter(*q.target_ds);
    const pcl_pwclo::BaselineOptions options;
    q.source_normals = pcl_pwclo::estimateNormals(q.source_ds, options.normal_k);
    q.target_normals = pcl_pwclo::estimateNormals(q.target_ds, options.normal_k);
    return q;
  }();
  return p;
}

enum Mode { kCold = 0, kRepeated = 1, kReuse = 2 };

template <typename PointT, typename Make>
void runAlign(benchmark::State& state, Make make, const typename pcl::PointCloud<PointT>::Ptr& src,
              const typename pcl::PointCloud<PointT>::Ptr& tgt) {
  using PointCloud = pcl::PointCloud<PointT>;
  auto reg = make();
  reg->setInputSource(src);
  reg->setInputTarget(tgt);
  PointCloud out;
  for (auto _ : state) {
    if (state.range(0) == kCold) {
      reg = make();
      reg->setInputSource(src);
      reg->setInputTarget(tgt);
    } else if (state.range(0) == kRepeated) {
      typename PointCloud::Ptr s(new PointCloud(*src)), t(new PointCloud(*tgt));  // nothing can be cached
      reg->setInputSource(s);
      reg->setInputTarget(t);
    }
    reg->align(out);
    benchmark::DoNotOptimize(reg->getFinalTransformation());
  }
  state.counters["points"] = double(src->size());
}

pcl::Registration<pcl::PointXYZ, pcl::PointXYZ>::Ptr makePwclo() {
  auto r = pcl::make_shared<pcl_pwclo::PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ>>();
  if (const char* m = std::getenv("PWCLO_MODEL")) r->setModelPath(m);
  return r;
}
pcl::Registration<pcl::PointXYZ, pcl::PointXYZ>::Ptr makeIcp() {
  auto r = pcl::make_shared<pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>>();
  pcl_pwclo::applyCorrespondenceOptions(*r, pcl_pwclo::BaselineOptions{});
  return r;
}
pcl::Registration<pcl::PointNormal, pcl::PointNormal>::Ptr makeIcpPlane() {
  auto r = pcl::make_shared<pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal>>();
  pcl_pwclo::applyCorrespondenceOptions(*r, pcl_pwclo::BaselineOptions{});
  return r;
}
pcl::Registration<pcl::PointXYZ, pcl::PointXYZ>::Ptr makeGicp() {
  auto r = pcl::make_shared<pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>>();
  pcl_pwclo::applyCorrespondenceOptions(*r, pcl_pwclo::BaselineOptions{});
  return r;
}
pcl::Registration<pcl::PointXYZ, pcl::PointXYZ>::Ptr makeNdt() {
  auto r = pcl::make_shared<pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ>>();
  pcl_pwclo::applyNdtOptions(*r, pcl_pwclo::BaselineOptions{});
  return r;
}

void BM_Pwclo(benchmark::State& s) {
  runAlign<pcl::PointXYZ>(s, makePwclo, pair().source, pair().target);
}
void BM_PclIcp(benchmark::State& s) {
  runAlign<pcl::PointXYZ>(s, makeIcp, pair().source_ds, pair().target_ds);
}
void BM_PclIcpPlane(benchmark::State& s) {
  runAlign<pcl::PointNormal>(s, makeIcpPlane, pair().source_normals, pair().target_normals);
}
void BM_PclGicp(benchmark::State& s) {
  runAlign<pcl::PointXYZ>(s, makeGicp, pair().source_ds, pair().target_ds);
}
void BM_PclNdt(benchmark::State& s) {
  runAlign<pcl::PointXYZ>(s, makeNdt, pair().source_ds, pair().target_ds);
}

}  // namespace

// Arg: 0 cold, 1 repeated, 2 reuse. PCL's methods get the 0.25 m voxel-downsampled pair (the
// downsampling, and point-to-plane's normals, are not timed here); PWCLO-Net gets the raw scans
// and samples its N points.
BENCHMARK(BM_Pwclo)->Arg(kCold)->Arg(kRepeated)->Arg(kReuse)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PclIcp)->Arg(kCold)->Arg(kRepeated)->Arg(kReuse)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PclIcpPlane)->Arg(kCold)->Arg(kRepeated)->Arg(kReuse)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PclGicp)->Arg(kCold)->Arg(kRepeated)->Arg(kReuse)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PclNdt)->Arg(kCold)->Arg(kRepeated)->Arg(kReuse)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
