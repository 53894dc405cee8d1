#include "pcl_pwclo/util/model_path.h"

#include <cstdlib>
#include <filesystem>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {

std::vector<std::string> defaultModelCandidates() {
  std::vector<std::string> out;
  if (const char* env = std::getenv("PWCLO_MODEL"); env && *env) out.emplace_back(env);
  out.push_back(std::string(PWCLO_SOURCE_DIR) + "/models/" + kDefaultModelFile);
  out.push_back(std::string(PWCLO_INSTALL_DATADIR) + "/models/" + kDefaultModelFile);
  return out;
}

std::string defaultModelPath() {
  const auto candidates = defaultModelCandidates();
  for (const auto& c : candidates) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(c, ec)) return c;
  }
  std::string list;
  for (const auto& c : candidates) list += "\n  " + c;
  throw Error("no PWCLO-Net model found; searched:" + list +
              "\nset PWCLO_MODEL=FILE, pass a model path (setModelPath / --model), or train one with pwclo_train");
}

}  // namespace pcl_pwclo
