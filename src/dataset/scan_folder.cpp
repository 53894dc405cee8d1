#include "pcl_pwclo/dataset/scan_folder.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {
namespace fs = std::filesystem;

ScanFolder::ScanFolder(const std::string& folder, std::vector<std::string> extensions, ScanReader reader)
    : folder_(folder), reader_(std::move(reader)) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw Error(folder + ": no such folder of scans");
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (std::find(extensions.begin(), extensions.end(), ext) != extensions.end()) {
      paths_.push_back(entry.path().string());
    }
  }
  std::sort(paths_.begin(), paths_.end());
  if (paths_.empty()) {
    std::string list;
    for (const auto& e : extensions) list += (list.empty() ? "" : " ") + e;
    throw Error(folder + ": no scans (" + list + ") in the folder");
  }
}

Scan ScanFolder::scan(std::size_t i) const {
  return reader_(scanPath(i));
}

std::string ScanFolder::scanPath(std::size_t i) const {
  if (i >= paths_.size()) {
    throw Error(folder_ + ": scan " + std::to_string(i) + " out of range (" + std::to_string(paths_.size()) +
                " scans)");
  }
  return paths_[i];
}

}  // namespace pcl_pwclo
