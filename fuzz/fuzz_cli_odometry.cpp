// The command line of pwclo_odometry (src/tools/pcl/pwclo_odometry_cli.h), in process: the input
// is split at NUL and newline bytes into argv. Parsing gives the options or a CLI::ParseError
// (what CLI11_PARSE turns into a usage message), never another exception or a crash; parsed
// required options are set.
#include <cstdlib>
#include <vector>

#include "fuzz_common.h"
#include "pwclo_odometry_cli.h"

PWCLO_FUZZ_TARGET({
  std::vector<std::string> args{"pwclo_odometry"};
  std::string cur;
  for (char c : input) {
    if (c == '\0' || c == '\n') {
      args.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) args.push_back(cur);
  if (args.size() > 64) return 0;
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  CLI::App app;
  pcl_pwclo::tools::OdometryArgs parsed;
  pcl_pwclo::tools::setupOdometryCli(app, parsed);
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError&) {
    return 0;
  }
  if (parsed.method_name.empty() && app.count("--method") == 0) std::abort();
  if (app.count("--out") == 0) std::abort();
})
