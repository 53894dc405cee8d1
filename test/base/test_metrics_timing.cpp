// The time per frame pair beside the metric: latency statistics against known answers, reading
// pwclo_odometry's NN_timings.csv / NN_summary.txt (pooled over sequences, partial and malformed
// folders), and the timing block, table.md, timings.csv and time plot data of an evaluation.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pcl_pwclo/metrics/evaluation.h"
#include "pcl_pwclo/metrics/latency.h"
#include "pcl_pwclo/metrics/plot.h"
#include "pcl_pwclo/metrics/report.h"
#include "pcl_pwclo/metrics/timing.h"
#include "pcl_pwclo/util/error.h"
#include "test_util.h"

using namespace pcl_pwclo;
namespace fs = std::filesystem;

namespace {

// pwclo_odometry's NN_timings.csv: frame 0 (preprocessing only) and then one row per pair.
std::string timingsCsv(const std::vector<double>& pair_ms) {
  std::string text = "frame,preprocess_ms,register_ms,total_ms,converged\n0,5.000,0.000,5.000,1\n";
  for (std::size_t j = 0; j < pair_ms.size(); ++j) {
    text += std::to_string(j + 1) + ",1.000," + std::to_string(pair_ms[j] - 1.0) + "," + std::to_string(pair_ms[j]) +
            ",1\n";
  }
  return text;
}

std::string summaryText(int threads, const std::string& guess, double peak) {
  return "method icp\nparameters voxel 0.25 m, PCL 1.13.0, 1 thread\nthreads " + std::to_string(threads) + "\nguess " +
         guess + "\nframes 4\npairs 3\nms_per_pair_median 2.00\npeak_rss_mib " + std::to_string(peak) + "\n";
}

std::string straight(std::size_t frames) {
  std::string text;
  for (std::size_t i = 0; i < frames; ++i) text += "1 0 0 0 0 1 0 0 0 0 1 " + std::to_string(double(i)) + "\n";
  return text;
}

}  // namespace

TEST(Latency, KnownPercentiles) {
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);  // any order
  const LatencySummary s = summarizeLatencies(v);
  EXPECT_EQ(s.pairs, 100u);
  EXPECT_DOUBLE_EQ(s.median_ms, 50.5);
  EXPECT_DOUBLE_EQ(s.p90_ms, 90);
  EXPECT_DOUBLE_EQ(s.p99_ms, 99);
  EXPECT_DOUBLE_EQ(s.max_ms, 100);
  EXPECT_DOUBLE_EQ(s.mean_ms, 50.5);
  const LatencySummary three = summarizeLatencies({3, 1, 2});
  EXPECT_DOUBLE_EQ(three.median_ms, 2);
  EXPECT_DOUBLE_EQ(three.p90_ms, 3);  // nearest rank: ceil(0.9 * 3) = 3rd
  EXPECT_EQ(summarizeLatencies({}).pairs, 0u);
}

TEST(MetricsTiming, PooledOverSequencesFrameZeroSkipped) {
  pcl_pwclo::test_util::TempDir tmp;
  pcl_pwclo::test_util::writeText(tmp.file("m/07_timings.csv"), timingsCsv({1, 2, 3}));
  pcl_pwclo::test_util::writeText(tmp.file("m/08_timings.csv"), timingsCsv({10, 20}));
  pcl_pwclo::test_util::writeText(tmp.file("m/07_summary.txt"), summaryText(1, "identity", 300.5));
  pcl_pwclo::test_util::writeText(tmp.file("m/08_summary.txt"), summaryText(2, "identity", 410.0));
  const auto t = readMethodTiming(tmp.file("m"), {"07", "08"});
  ASSERT_TRUE(t);
  ASSERT_EQ(t->sequences.size(), 2u);
  EXPECT_EQ(t->sequences[0].pair_ms, (std::vector<double>{1, 2, 3}));
  EXPECT_DOUBLE_EQ(t->sequences[0].summary.median_ms, 2);
  EXPECT_EQ(t->pooled.pairs, 5u);            // the frame-0 rows (5 ms) are not pairs
  EXPECT_DOUBLE_EQ(t->pooled.median_ms, 3);  // of {1, 2, 3, 10, 20}
  EXPECT_DOUBLE_EQ(t->pooled.max_ms, 20);
  EXPECT_DOUBLE_EQ(t->peak_rss_mib, 410.0);  // the largest run
  EXPECT_EQ(t->threads, -1);                 // 1 and 2: differ
  EXPECT_EQ(t->guess, "identity");
}

TEST(MetricsTiming, NoneMissingSomeAndMalformed) {
  pcl_pwclo::test_util::TempDir tmp;
  fs::create_directories(tmp.file("empty"));
  EXPECT_FALSE(readMethodTiming(tmp.file("empty"), {"07"}));

  pcl_pwclo::test_util::writeText(tmp.file("partial/07_timings.csv"), timingsCsv({1, 2}));
  {
    pcl_pwclo::test_util::WarningCapture warnings;
    EXPECT_FALSE(readMethodTiming(tmp.file("partial"), {"07", "08"}));
    ASSERT_EQ(warnings.messages.size(), 1u);
    EXPECT_NE(warnings.messages[0].find("08"), std::string::npos) << warnings.messages[0];
  }
  // no summary: times without peak memory, threads or guess
  const auto t = readMethodTiming(tmp.file("partial"), {"07"});
  ASSERT_TRUE(t);
  EXPECT_TRUE(std::isnan(t->peak_rss_mib));
  EXPECT_EQ(t->threads, 0);

  pcl_pwclo::test_util::writeText(tmp.file("bad/07_timings.csv"),
                                  "frame,preprocess_ms,register_ms,total_ms,converged\n0,1,0,1,1\n1,1,2,x,1\n");
  EXPECT_PWCLO_ERROR(readMethodTiming(tmp.file("bad"), {"07"}), "07_timings.csv:3");
  pcl_pwclo::test_util::writeText(tmp.file("nohead/07_timings.csv"), "frame,ms\n0,1\n");
  EXPECT_PWCLO_ERROR(readMethodTiming(tmp.file("nohead"), {"07"}), "no total_ms column");
  pcl_pwclo::test_util::writeText(tmp.file("badsum/07_timings.csv"), timingsCsv({1}));
  pcl_pwclo::test_util::writeText(tmp.file("badsum/07_summary.txt"), "threads many\n");
  EXPECT_PWCLO_ERROR(readMethodTiming(tmp.file("badsum"), {"07"}), "07_summary.txt:1");
}

TEST(MetricsTiming, ReportsCarryTheTimeOfMethodsThatHaveIt) {
  pcl_pwclo::test_util::TempDir tmp;
  pcl_pwclo::test_util::writeText(tmp.file("gt/00.txt"), straight(30));
  pcl_pwclo::test_util::writeText(tmp.file("timed/00.txt"), straight(30));
  std::vector<double> ms(29, 40.0);
  ms[7] = 900.0;
  pcl_pwclo::test_util::writeText(tmp.file("timed/00_timings.csv"), timingsCsv(ms));
  pcl_pwclo::test_util::writeText(tmp.file("timed/00_summary.txt"), summaryText(1, "constant-velocity", 123.4));
  pcl_pwclo::test_util::writeText(tmp.file("untimed/00.txt"), straight(30));
  MetricOptions o;
  o.lengths_m = {5};  // enough records for every plot
  o.step_frames = 5;
  const Evaluation ev = evaluateFolders(tmp.file("gt"), {tmp.file("timed"), tmp.file("untimed")}, {}, o);
  ASSERT_TRUE(ev.methods[0].timing);
  EXPECT_FALSE(ev.methods[1].timing);

  const std::string table = formatTable(ev);
  for (const char* s :
       {"Time per frame pair [ms]", "median", "p99", "peak MiB", "  40.0", " 900.0", "123", "constant-velocity"}) {
    EXPECT_NE(table.find(s), std::string::npos) << s << "\n" << table;
  }
  const std::string md = formatMarkdownTable(ev);
  EXPECT_NE(md.find("| Method | 00 | Mean | ms median | p90 | p99 | max | peak MiB | threads | guess |"),
            std::string::npos)
      << md;
  EXPECT_NE(
      md.find("| timed | 0.00 / 0.00 | 0.00 / 0.00 | 40.0 | 40.0 | 900.0 | 900.0 | 123 | 1 | constant-velocity |"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| untimed | 0.00 / 0.00 | 0.00 / 0.00 | - | - |"), std::string::npos) << md;
  const std::string csv = formatTimingsCsv(ev);
  EXPECT_NE(csv.find("timed,00,29,40,40,900,900,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("timed,all,29,"), std::string::npos) << csv;
  EXPECT_EQ(csv.find("untimed"), std::string::npos) << csv;
  const std::string json = formatJson(ev);
  EXPECT_NE(json.find("\"timing\": null"), std::string::npos);
  EXPECT_NE(json.find("\"p99_ms\": 900"), std::string::npos) << json;

  writeReports(tmp.file("out"), ev);
  for (const char* f : {"table.txt", "table.md", "timings.csv"}) {
    EXPECT_TRUE(fs::exists(fs::path(tmp.file("out")) / f)) << f;
  }
  writePlots(tmp.file("out"), ev);
  EXPECT_TRUE(fs::exists(tmp.file("out/plots/time_00.gp")));
  EXPECT_TRUE(fs::exists(tmp.file("out/plots/data/time_00_m0.dat")));
  EXPECT_FALSE(fs::exists(tmp.file("out/plots/data/time_00_m1.dat")));  // no timings: no line
}

TEST(MetricsTiming, NoTimingsNoTimingOutput) {
  pcl_pwclo::test_util::TempDir tmp;
  pcl_pwclo::test_util::writeText(tmp.file("gt/00.txt"), straight(30));
  pcl_pwclo::test_util::writeText(tmp.file("m/00.txt"), straight(30));
  MetricOptions o;
  o.lengths_m = {10};
  const Evaluation ev = evaluateFolders(tmp.file("gt"), {tmp.file("m")}, {}, o);
  EXPECT_EQ(formatTable(ev).find("Time per frame pair"), std::string::npos);
  EXPECT_EQ(formatMarkdownTable(ev).find("ms median"), std::string::npos);
  writeReports(tmp.file("out"), ev);
  EXPECT_FALSE(fs::exists(tmp.file("out/timings.csv")));
  EXPECT_TRUE(fs::exists(tmp.file("out/table.md")));
}
