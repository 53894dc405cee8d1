#include "pcl_pwclo/io/scan_io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "pcl_pwclo/core/error.h"
#include "pcl_pwclo/core/kitti.h"

namespace pcl_pwclo {
namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool hasField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  return std::any_of(blob.fields.begin(), blob.fields.end(), [&](const pcl::PCLPointField& f) { return f.name == name; });
}

}  // namespace

pwclo::Scan readScanFile(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".bin") return pwclo::readVelodyneBin(path);
  if (ext != ".pcd" && ext != ".ply") {
    throw pwclo::Error(path + ": unsupported scan format '" + ext + "'; use .bin (KITTI), .pcd or .ply");
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw pwclo::Error(path + ": file not found (check the path)");

  pcl::PCLPointCloud2 blob;
  int rc = -1;
  try {
    if (ext == ".pcd") {
      // PCL 1.13's PCDReader::read crashes on a file whose header has no FIELDS (any text file):
      // check the header first.
      pcl::PCDReader reader;
      pcl::PCLPointCloud2 header;
      Eigen::Vector4f origin;
      Eigen::Quaternionf orientation;
      int version = 0, data_type = 0;
      unsigned int data_idx = 0;
      if (reader.readHeader(path, header, origin, orientation, version, data_type, data_idx) < 0 ||
          header.fields.empty()) {
        throw pwclo::Error(path + ": cannot parse the .pcd file (no valid PCD header with FIELDS); "
                           "the file is corrupt or not a point cloud");
      }
      rc = reader.read(path, blob);
    } else {
      pcl::PLYReader reader;
      rc = reader.read(path, blob);
    }
  } catch (const std::exception& e) {
    throw pwclo::Error(path + ": cannot parse the " + ext + " file (" + e.what() + ")");
  }
  if (rc < 0) throw pwclo::Error(path + ": cannot parse the " + ext + " file (corrupt or not a point cloud)");
  if (!hasField(blob, "x") || !hasField(blob, "y") || !hasField(blob, "z")) {
    throw pwclo::Error(path + ": the cloud has no x, y, z fields");
  }
  pwclo::Scan scan;
  if (hasField(blob, "intensity")) {
    pcl::PointCloud<pcl::PointXYZI> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    scan.resize(static_cast<Eigen::Index>(cloud.size()), 4);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      scan.row(static_cast<Eigen::Index>(i)) << cloud[i].x, cloud[i].y, cloud[i].z, cloud[i].intensity;
    }
  } else {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    scan.resize(static_cast<Eigen::Index>(cloud.size()), 4);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      scan.row(static_cast<Eigen::Index>(i)) << cloud[i].x, cloud[i].y, cloud[i].z, 0.0f;
    }
  }
  return scan;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr toCloudXYZ(const pwclo::Scan& scan) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(static_cast<std::size_t>(scan.rows()));
  for (Eigen::Index i = 0; i < scan.rows(); ++i) (*cloud)[std::size_t(i)] = pcl::PointXYZ(scan(i, 0), scan(i, 1), scan(i, 2));
  cloud->is_dense = false;
  return cloud;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr loadCloudXYZ(const std::string& path) { return toCloudXYZ(readScanFile(path)); }

std::unique_ptr<pwclo::ScanFolder> makeScanFolder(const std::string& folder) {
  return std::make_unique<pwclo::ScanFolder>(folder, std::vector<std::string>{".bin", ".pcd", ".ply"}, readScanFile);
}

}  // namespace pcl_pwclo
