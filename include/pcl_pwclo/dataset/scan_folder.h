// A folder of scans (sorted by file name) as a sequence without ground truth.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "pcl_pwclo/dataset/kitti.h"

namespace pcl_pwclo {

/// Reads one scan file into x y z reflectance rows.
using ScanReader = std::function<Scan(const std::string& path)>;

class ScanFolder : public ScanSequence {
 public:
  /// Lists the files of `folder` whose extension is one of `extensions` (lower case, with the dot),
  /// sorted by name. The default reader handles .bin only; the PCL adapter's makeScanFolder()
  /// (pcl_pwclo/io/scan_io.h) adds .pcd and .ply.
  explicit ScanFolder(const std::string& folder, std::vector<std::string> extensions = {".bin"},
                      ScanReader reader = readVelodyneBin);

  std::size_t size() const override { return paths_.size(); }
  Scan scan(std::size_t i) const override;
  std::string scanPath(std::size_t i) const override;
  const std::vector<std::string>& paths() const { return paths_; }

 private:
  std::string folder_;
  std::vector<std::string> paths_;
  ScanReader reader_;
};

}  // namespace pcl_pwclo
