// Bad input to the evaluation: clear errors naming the file, the value and the fix; folder layouts;
// sequence and length lists; the reports written from an evaluation.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/metrics/evaluation.h"
#include "pcl_pwclo/metrics/input.h"
#include "pcl_pwclo/metrics/report.h"
#include "pcl_pwclo/util/file_io.h"
#include "test_util.h"

using namespace pcl_pwclo;
namespace fs = std::filesystem;

namespace {

const std::string kIdentityLine = "1 0 0 0 0 1 0 0 0 0 1 0\n";

std::string poseLine(const SE3& T) {
  std::ostringstream s;
  s.precision(17);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) s << (r || c ? " " : "") << T(r, c);
  return s.str() + "\n";
}

std::string straightText(std::size_t frames, double spacing_m) {
  std::string text;
  for (std::size_t i = 0; i < frames; ++i) {
    SE3 T = SE3::Identity();
    T(2, 3) = spacing_m * static_cast<double>(i);
    text += poseLine(T);
  }
  return text;
}

std::string gtDir(const pcl_pwclo::test_util::TempDir& tmp) {
  return tmp.file("kitti/poses");
}

}  // namespace

TEST(MetricsInput, DifferentRowCountNamesBothCounts) {
  pcl_pwclo::test_util::TempDir tmp;
  pcl_pwclo::test_util::writeText(tmp.file("kitti/poses/07.txt"), straightText(1101, 0.7));
  pcl_pwclo::test_util::writeText(tmp.file("mine/07.txt"), straightText(1100, 0.7));
  EXPECT_PWCLO_ERROR(evaluateFolders(tmp.file("kitti"), {tmp.file("mine")}, {"07"}, {}),
                     "07.txt: 1100 poses, but the ground truth");
  EXPECT_PWCLO_ERROR(evaluateFolders(tmp.file("kitti"), {tmp.file("mine")}, {"07"}, {}), "has 1101");
}

TEST(MetricsInput, MissingSequenceFileNamesThePathAndTheMethod) {
  pcl_pwclo::test_util::TempDir tmp;
  pcl_pwclo::test_util::writeText(tmp.file("kitti/poses/07.txt"), straightText(200, 1.0));
  pcl_pwclo::test_util::writeText(tmp.file("kitti/poses/08.txt"), straightText(200, 1.0));
  pcl_pwclo::test_util::writeText(tmp.file("mine/07.txt"), straightText(200, 1.0));
  EXPECT_PWCLO_ERROR(evaluateFolders(tmp.file("kitti"), {tmp.file("mine")}, {"07", "08"}, {}),
                     "mine/08.txt: missing: method 'mine' has no result for sequence 08");
  EXPECT_PWCLO_ERROR(evaluateFolders(tmp.file("kitti"), {tmp.file("mine")}, {"09"}, {}),
                     "no ground truth for sequence 09");
  EXPECT_PWCLO_ERROR(evaluateFolders(tmp.file("kitti"), {tmp.file("nothere")}, {"07"}, {}), "no such result folder");
}

TEST(MetricsInput, NonNumericLineNamesPathAndLine) {
  pcl_pwclo::test_util::TempDir tmp;
  pcl_pwclo::test_util::writeText(tmp.file("r.txt"), kIdentityLine + kIdentityLine + "1 0 0 zero 0 1 0 0 0 0 1 0\n");
  EXPECT_PWCLO_ERROR(readPosesForEvaluation(tmp.file("r.txt")), "r.txt:3");
  pcl_pwclo::test_util::writeText(tmp.file("s.txt"), kIdentityLine + "1 0 0 0 0 1 0 0 0 0 1\n");
  EXPECT_PWCLO_ERROR(readPosesForEvaluation(tmp.file("s.txt")), "11 numbers");
}

TEST(MetricsInput, NanPoseIsAnError) {
  pcl_pwclo::test_util::TempDir tmp;
  pcl_pwclo::test_util::writeText(tmp.file("r.txt"), kIdentityLine + "1 0 0 nan 0 1 0 0 0 0 1 0\n");
  EXPECT_PWCLO_ERROR(readPosesForEvaluation(tmp.file("r.txt")), "r.txt:2: NaN");
}

TEST(MetricsInput, EmptyFileIsAnError) {
  pcl_pwclo::test_util::TempDir tmp;
  pcl_pwclo::test_util::writeText(tmp.file("r.txt"), "\n");
  EXPECT_PWCLO_ERROR(readPosesForEvaluation(tmp.file("r.txt")), "no poses");
}

TEST(MetricsInput, SlightlyNonOrthonormalRotationIsOrthonormalisedWithAWarning) {
  pcl_pwclo::test_util::TempDir tmp;
  SE3 T = makeSE3(quatFromAxisAngle(Vec3::UnitY(), 0.3), Vec3(1, 2, 3));
  SE3 bad = T;
  bad.topLeftCorner<3, 3>() *= 1.0 + 1e-3;  // a scaled rotation, as accumulated float32 matrices
  pcl_pwclo::test_util::writeText(tmp.file("r.txt"), kIdentityLine + poseLine(bad) + poseLine(T));
  pcl_pwclo::test_util::WarningCapture warnings;
  const auto poses = readPosesForEvaluation(tmp.file("r.txt"));
  ASSERT_EQ(warnings.messages.size(), 1u);
  EXPECT_NE(warnings.messages[0].find("1 of 3 rotations were not orthonormal"), std::string::npos)
      << warnings.messages[0];
  EXPECT_NE(warnings.messages[0].find("frame 1"), std::string::npos);
  EXPECT_LT(orthonormalityError(Mat3(poses[1].topLeftCorner<3, 3>())), 1e-12);
  EXPECT_LT((poses[1] - T).cwiseAbs().maxCoeff(), 1e-12);  // the nearest rotation is T's
  EXPECT_EQ(poses[2], T);                                  // orthonormal poses are untouched
}

TEST(MetricsInput, TextRoundedRotationIsUsedAsIs) {
  // KITTI's own ground truth is orthonormal to ~3e-7 only; the devkit uses it as it is, so do we.
  pcl_pwclo::test_util::WarningCapture warnings;
  const auto path = pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses/04.txt";
  EXPECT_EQ(readPosesForEvaluation(path), readPosesKitti(path));
  EXPECT_TRUE(warnings.messages.empty());
}

TEST(MetricsInput, FarFromOrthonormalRotationIsRejected) {
  pcl_pwclo::test_util::TempDir tmp;
  // a transposed-translation mix-up: a rotation block that is no rotation at all
  pcl_pwclo::test_util::writeText(tmp.file("r.txt"), kIdentityLine + "1 0 0 0 0 1 0 0 0 0.5 1 0\n");
  EXPECT_PWCLO_ERROR(readPosesForEvaluation(tmp.file("r.txt")), "r.txt: pose 2 (frame 1) is not a rotation");
}

TEST(MetricsInput, GroundTruthFolderLayouts) {
  pcl_pwclo::test_util::TempDir tmp;
  pcl_pwclo::test_util::writeText(tmp.file("root/poses/00.txt"), kIdentityLine);
  pcl_pwclo::test_util::writeText(tmp.file("flat/03.txt"), kIdentityLine);
  pcl_pwclo::test_util::writeText(tmp.file("flat/notes.txt"), "hello");
  EXPECT_EQ(groundTruthPoseDir(tmp.file("root")), (fs::path(tmp.file("root")) / "poses").string());
  EXPECT_EQ(groundTruthPoseDir(tmp.file("flat")), tmp.file("flat"));
  EXPECT_EQ(sequencesInFolder(tmp.file("flat")), std::vector<std::string>{"03"});
  fs::create_directories(tmp.file("empty"));
  EXPECT_PWCLO_ERROR(groundTruthPoseDir(tmp.file("empty")), "neither poses/NN.txt nor NN.txt");
  EXPECT_PWCLO_ERROR(groundTruthPoseDir(tmp.file("absent")), "no such folder");
  EXPECT_EQ(groundTruthPoseDir(pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses"),
            pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses");
}

TEST(MetricsInput, SequenceAndLengthLists) {
  EXPECT_EQ(parseSequenceList("07,08,09,10"), (std::vector<std::string>{"07", "08", "09", "10"}));
  EXPECT_EQ(parseSequenceList("7, 8"), (std::vector<std::string>{"07", "08"}));
  EXPECT_EQ(parseSequenceList("00-10").size(), 11u);
  EXPECT_EQ(parseSequenceList("00-02,05"), (std::vector<std::string>{"00", "01", "02", "05"}));
  EXPECT_EQ(parseSequenceList("city_a"), (std::vector<std::string>{"city_a"}));
  EXPECT_PWCLO_ERROR(parseSequenceList("07,,08"), "empty item");
  EXPECT_PWCLO_ERROR(parseSequenceList("10-07"), "backwards");
  EXPECT_EQ(parseLengthList("10,20.5"), (std::vector<double>{10, 20.5}));
  EXPECT_PWCLO_ERROR(parseLengthList("100,abc"), "'abc' is not a positive length");
  EXPECT_PWCLO_ERROR(parseLengthList("-5"), "not a positive length");
  EXPECT_PWCLO_ERROR(parseLengthList(""), "no length given");
}

TEST(MetricsInput, MethodNameIsTheFolderName) {
  EXPECT_EQ(methodName("runs/pwclo"), "pwclo");
  EXPECT_EQ(methodName("runs/pwclo/"), "pwclo");
  EXPECT_EQ(methodName("/a/b/icp_p2p/."), "icp_p2p");
}

// ---- an evaluation and its reports -----------------------------------------------------------

TEST(MetricsReport, TwoMethodsAllThreeAveragesLabelled) {
  pcl_pwclo::test_util::TempDir tmp;
  const std::string gt = pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses";
  const std::string golden = pcl_pwclo::test_util::dataDir() + "/../test/data/metrics/04_perturbed_seed42.txt";
  fs::create_directories(tmp.file("perturbed"));
  fs::copy_file(golden, tmp.file("perturbed/04.txt"));
  fs::copy_file(gt + "/07.txt", tmp.file("perturbed/07.txt"));
  fs::create_directories(tmp.file("exact"));
  fs::copy_file(gt + "/04.txt", tmp.file("exact/04.txt"));
  fs::copy_file(gt + "/07.txt", tmp.file("exact/07.txt"));

  const Evaluation ev = evaluateFolders(gt, {tmp.file("perturbed"), tmp.file("exact")}, {}, {});
  ASSERT_EQ(ev.sequences, (std::vector<std::string>{"04", "07"}));
  ASSERT_EQ(ev.methods.size(), 2u);
  const MethodEvaluation& p = ev.methods[0];
  EXPECT_EQ(p.name, "perturbed");
  EXPECT_EQ(p.sequences[0].records.size(), 43u);
  EXPECT_EQ(p.sequences[1].records.size(), 317u);
  EXPECT_EQ(p.sequences[1].mean.t_rel_pct, 0.0);  // 07 is the ground truth itself
  // mean of sequences = (t04 + 0) / 2; pooled = t04 x 43 / 360
  const double t04 = p.sequences[0].mean.t_rel_pct;
  EXPECT_NEAR(p.mean_of_sequences.t_rel_pct, t04 / 2.0, 1e-12);
  EXPECT_NEAR(p.pooled.t_rel_pct, t04 * 43.0 / 360.0, 1e-12);
  EXPECT_EQ(p.pooled.records, 360u);
  EXPECT_EQ(ev.methods[1].pooled.t_rel_pct, 0.0);

  const std::string table = formatTable(ev);
  for (const char* s : {"t_rel", "r_rel", "deg/100 m", "%", "Mean of seqs", "Pooled", "perturbed", "exact", "ATE [m]",
                        "100..800 m", "double"}) {
    EXPECT_NE(table.find(s), std::string::npos) << s << "\n" << table;
  }
  const std::string csv = formatCsv(ev);
  EXPECT_NE(csv.find("perturbed,04,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("perturbed,mean_of_sequences,"), std::string::npos);
  EXPECT_NE(csv.find("perturbed,pooled,"), std::string::npos);
  const std::string json = formatJson(ev);
  for (const char* s : {"\"mean_of_sequences\"", "\"pooled\"", "\"t_rel_pct\"", "\"r_rel_deg_per_100m\"",
                        "\"records\": 43", "\"kitti_standard_segments\": true"}) {
    EXPECT_NE(json.find(s), std::string::npos) << s;
  }

  writeReports(tmp.file("out"), ev);
  for (const char* f : {"table.txt", "metrics.csv", "metrics.json", "records.csv"}) {
    EXPECT_TRUE(fs::exists(fs::path(tmp.file("out")) / f)) << f;
  }
  // records.csv: a header and one line per record
  std::ifstream in(tmp.file("out/records.csv"));
  std::size_t lines = 0;
  for (std::string l; std::getline(in, l);) ++lines;
  EXPECT_EQ(lines, 1u + 2u * 360u);
}

TEST(MetricsReport, OtherLengthsAndNoRecordSequencesAreSaidSo) {
  pcl_pwclo::test_util::TempDir tmp;
  pcl_pwclo::test_util::writeText(tmp.file("gt/01.txt"), straightText(300, 1.0));
  pcl_pwclo::test_util::writeText(tmp.file("gt/02.txt"), straightText(30, 1.0));  // 29 m: no 50 m segment
  pcl_pwclo::test_util::writeText(tmp.file("m/01.txt"), straightText(300, 1.01));
  pcl_pwclo::test_util::writeText(tmp.file("m/02.txt"), straightText(30, 1.01));
  MetricOptions o;
  o.lengths_m = {50, 100};
  pcl_pwclo::test_util::WarningCapture warnings;
  const Evaluation ev = evaluateFolders(tmp.file("gt"), {tmp.file("m")}, {}, o);
  ASSERT_EQ(warnings.messages.size(), 1u);
  EXPECT_NE(warnings.messages[0].find("sequence 02"), std::string::npos);
  EXPECT_FALSE(ev.methods[0].sequences[1].mean.hasValue());
  EXPECT_EQ(ev.methods[0].mean_of_sequences.sequences, 1u);
  EXPECT_DOUBLE_EQ(ev.methods[0].mean_of_sequences.t_rel_pct, ev.methods[0].sequences[0].mean.t_rel_pct);

  const std::string table = formatTable(ev);
  EXPECT_NE(table.find("NOT the KITTI benchmark's"), std::string::npos) << table;
  EXPECT_NE(table.find("  -  "), std::string::npos) << table;  // no value, not 0
  EXPECT_NE(formatCsv(ev).find("m,02,,,0,"), std::string::npos) << formatCsv(ev);
  const std::string json = formatJson(ev);
  EXPECT_NE(json.find("\"kitti_standard_segments\": false"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(json)["segment_lengths_m"], nlohmann::json({50, 100})) << json;
  EXPECT_NE(json.find("\"t_rel_pct\": null"), std::string::npos);
}

TEST(MetricsReport, FoldersOfTheSameNameKeepTheirPaths) {
  pcl_pwclo::test_util::TempDir tmp;
  const std::string gt = pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses";
  for (const char* dir : {"a/run", "b/run"}) {
    fs::create_directories(tmp.file(dir));
    fs::copy_file(gt + "/04.txt", fs::path(tmp.file(dir)) / "04.txt");
  }
  const Evaluation ev = evaluateFolders(gt, {tmp.file("a/run"), tmp.file("b/run")}, {"04"}, {});
  EXPECT_EQ(ev.methods[0].name, tmp.file("a/run"));
  EXPECT_EQ(ev.methods[1].name, tmp.file("b/run"));
}

// One-pair errors by hand: ground truth 1 m a frame along z; the result moves 1 m a frame except
// pairs 3 (1.5 m) and 7 (0.8 m): errors 0, 0, 0.5, 0, 0, 0, 0.2, 0, 0, 0 over 10 pairs.
TEST(MetricsReport, OnePairErrorsAreEachPairsOwnAndTheirQuantiles) {
  pcl_pwclo::test_util::TempDir tmp;
  pcl_pwclo::test_util::writeText(tmp.file("gt/05.txt"), straightText(11, 1.0));
  std::string text;
  double z = 0.0;
  for (int i = 0; i <= 10; ++i) {
    if (i > 0) z += i == 3 ? 1.5 : (i == 7 ? 0.8 : 1.0);
    SE3 T = SE3::Identity();
    T(2, 3) = z;
    text += poseLine(T);
  }
  pcl_pwclo::test_util::writeText(tmp.file("m/05.txt"), text);
  MetricOptions o;
  o.lengths_m = {5};
  const Evaluation ev = evaluateFolders(tmp.file("gt"), {tmp.file("m")}, {}, o);
  const std::string csv = formatPairsCsv(ev);
  std::istringstream in(csv);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 11u);  // header + 10 pairs (frame 0 has no pair)
  EXPECT_EQ(lines[0],
            "method,sequence,frame,relative_t_m,relative_r_deg,position_error_m,distance_m,relative_r_x_deg,"
            "relative_r_y_deg,relative_r_z_deg");
  EXPECT_EQ(lines[3].rfind("m,05,3,0.5,0,", 0), 0u) << lines[3];
  EXPECT_EQ(lines[7].rfind("m,05,7,0.2", 0), 0u) << lines[7];  // 0.2 up to rounding
  EXPECT_EQ(lines[1].rfind("m,05,1,0,0,", 0), 0u) << lines[1];
  // nearest-rank quantiles of {0 x 8, 0.2, 0.5}: median 0, p95 = the 10th value = 0.5
  const std::string table = formatTable(ev);
  EXPECT_NE(table.find("One-pair errors"), std::string::npos) << table;
  EXPECT_NE(table.find("0.000  0.500  0.000  0.000"), std::string::npos) << table;
  // A translation-only result: no rotation bias, printed as such.
  EXPECT_NE(table.find("One-pair rotation bias"), std::string::npos) << table;
  EXPECT_NE(table.find("0.0000   0.0000   0.0000"), std::string::npos) << table;
}
