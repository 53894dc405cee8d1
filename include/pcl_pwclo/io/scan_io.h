// Scan input through PCL: KITTI .bin, PCD and PLY files as x y z reflectance rows.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <memory>
#include <string>

#include "pcl_pwclo/dataset/scan_folder.h"

namespace pcl_pwclo {

/// Reads a .bin (KITTI velodyne), .pcd or .ply scan. The reflectance column comes from an
/// `intensity` field when the file has one (else 0). Throws pcl_pwclo::Error naming the path for a
/// missing, unreadable or unsupported file.
pcl_pwclo::Scan readScanFile(const std::string& path);

/// The x y z of a scan as a PCL cloud (reflectance dropped; NaN rows kept, is_dense = false).
pcl::PointCloud<pcl::PointXYZ>::Ptr toCloudXYZ(const pcl_pwclo::Scan& scan);
/// readScanFile, then toCloudXYZ.
pcl::PointCloud<pcl::PointXYZ>::Ptr loadCloudXYZ(const std::string& path);

/// A folder of .bin, .pcd and .ply scans, sorted by file name, as a sequence without ground truth.
std::unique_ptr<pcl_pwclo::ScanFolder> makeScanFolder(const std::string& folder);

}  // namespace pcl_pwclo
