// scripts/validation-suite.sh (the shipping rules' validation measurement, docs/model-card.md) on bad
// input: each case stops with status 2 before any run, and the message names the file and the fix.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "pcl_pwclo/util/model_path.h"
#include "test_util.h"

namespace {

const std::string kScript = pcl_pwclo::test_util::dataDir() + "/../scripts/validation-suite.sh";

struct ScriptRun {
  int rc = -1;
  std::string output;  // stdout and stderr together
};

ScriptRun runSuite(const pcl_pwclo::test_util::TempDir& tmp, const std::string& args) {
  const std::string log = tmp.file("suite_output.txt");
  const std::string cmd =
      "PWCLO_BUILD_DIR='" + std::string(PWCLO_TOOLS_DIR) + "' '" + kScript + "' " + args + " > '" + log + "' 2>&1";
  const int status = std::system(cmd.c_str());
  ScriptRun r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::stringstream ss;
  ss << std::ifstream(log).rdbuf();
  r.output = ss.str();
  return r;
}

// A training dataset that has the folder of validation sequence 06 (enough for the checks).
std::string synthWith06(const pcl_pwclo::test_util::TempDir& tmp) {
  std::filesystem::create_directories(tmp.file("synth/sequences/06"));
  return tmp.file("synth");
}

}  // namespace

TEST(ValidationSuite, AMissingModelIsNamed) {
  pcl_pwclo::test_util::TempDir tmp;
  const ScriptRun r = runSuite(tmp, "--synth '" + synthWith06(tmp) + "' '" + tmp.file("none.pwclo") + "' out");
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find(tmp.file("none.pwclo") + ": no such model file"), std::string::npos) << r.output;
}

TEST(ValidationSuite, AMissingValidationSequence06SaysHowToWriteIt) {
  pcl_pwclo::test_util::TempDir tmp;
  const ScriptRun r = runSuite(
      tmp, "--synth '" + tmp.file("empty") + "' '" + pcl_pwclo::defaultModelPath() + "' '" + tmp.file("out") + "'");
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find(tmp.file("empty") + "/sequences/06: missing"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("make-synthetic-dataset.sh"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(tmp.file("out")));
}

TEST(ValidationSuite, AReferenceWithoutMetricsIsRefused) {
  pcl_pwclo::test_util::TempDir tmp;
  const ScriptRun r = runSuite(tmp, "--synth '" + synthWith06(tmp) + "' --reference '" + tmp.path() + "' '" +
                                        pcl_pwclo::defaultModelPath() + "' '" + tmp.file("out") + "'");
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find(tmp.path() + "/metrics.csv: missing"), std::string::npos) << r.output;
}

// A folder of another seed where a validation sequence belongs is not measured as if it were it.
TEST(ValidationSuite, AValidationSequenceOfAnotherSeedIsRefused) {
  pcl_pwclo::test_util::TempDir tmp;
  for (int s = 0; s < 9; ++s) {  // every 70x sequence present (nothing to generate), 00 of seed 999
    const std::string dir = tmp.file("val/sequences/0" + std::to_string(s));
    pcl_pwclo::test_util::writeText(dir + "/synth.txt", "seed = " + std::to_string(s == 0 ? 999 : 701 + s) + "\n");
  }
  const ScriptRun r = runSuite(tmp, "--synth '" + synthWith06(tmp) + "' --val '" + tmp.file("val") + "' '" +
                                        pcl_pwclo::defaultModelPath() + "' '" + tmp.file("out") + "'");
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find(tmp.file("val") + "/sequences/00/synth.txt: seed 999, expected 701"), std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(tmp.file("out")));
}

TEST(ValidationSuite, AnUnknownOptionIsNamed) {
  pcl_pwclo::test_util::TempDir tmp;
  const ScriptRun r = runSuite(tmp, "--frames 3 model out");
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("unknown option '--frames'"), std::string::npos) << r.output;
}

TEST(ValidationSuite, HelpIsTheWholeHeaderCommentAndNoCode) {
  pcl_pwclo::test_util::TempDir tmp;
  const ScriptRun r = runSuite(tmp, "--help");
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("Usage: scripts/validation-suite.sh [options] MODEL OUT_DIR"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the runs' logs under OUT_DIR/runs."), std::string::npos) << r.output;  // its last line
  EXPECT_EQ(r.output.find("pipefail"), std::string::npos) << r.output;  // nothing after the comment
  EXPECT_EQ(r.output.find("dirname"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("#"), std::string::npos) << r.output;
}
