#include "pcl_pwclo/dataset/labels.h"

#include <cstdio>
#include <cstring>
#include <filesystem>

#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/file_io.h"

namespace pcl_pwclo {

void writeLabels(const std::string& path, const std::vector<std::uint32_t>& labels) {
  static_assert(sizeof(std::uint32_t) == 4, "labels are uint32");
  writeFileAtomic(
      path,
      [&](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(labels.data()),
                  static_cast<std::streamsize>(labels.size() * sizeof(std::uint32_t)));
      },
      /*binary=*/true);
}

std::vector<std::uint32_t> readLabels(const std::string& path, std::size_t expected_count) {
  const std::string bytes = readFileBytes(path);
  if (bytes.size() % 4 != 0)
    throw Error("label file '" + path + "': " + std::to_string(bytes.size()) +
                " bytes is not a multiple of 4 (one uint32 per point): truncated or not a label file");
  std::vector<std::uint32_t> labels(bytes.size() / 4);
  if (!labels.empty()) std::memcpy(labels.data(), bytes.data(), bytes.size());
  if (expected_count > 0 && labels.size() != expected_count)
    throw Error("label file '" + path + "' holds " + std::to_string(labels.size()) + " labels but its scan has " +
                std::to_string(expected_count) + " points: regenerate the sequence with pwclo_synth");
  return labels;
}

std::string labelPath(const std::string& root, const std::string& sequence, std::size_t frame) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu.label", frame);
  return (std::filesystem::path(root) / "sequences" / sequence / "labels" / name).string();
}

}  // namespace pcl_pwclo
