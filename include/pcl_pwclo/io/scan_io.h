// Scan input through PCL: KITTI .bin, PCD and PLY files as x y z reflectance rows.
#pragma once

#include <memory>
#include <string>

#include "pcl_pwclo/core/scan_folder.h"

namespace pcl_pwclo {

/// Reads a .bin (KITTI velodyne), .pcd or .ply scan. The reflectance column comes from an
/// `intensity` field when the file has one (else 0). Throws pwclo::Error naming the path for a
/// missing, unreadable or unsupported file.
pwclo::Scan readScanFile(const std::string& path);

/// A folder of .bin, .pcd and .ply scans, sorted by file name, as a sequence without ground truth.
std::unique_ptr<pwclo::ScanFolder> makeScanFolder(const std::string& folder);

}  // namespace pcl_pwclo
