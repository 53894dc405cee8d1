// PCD / PLY / BIN scan input through PCL.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/io/scan_io.h"
#include "test_util.h"

using pcl_pwclo::test_util::TempDir;

namespace {
pcl::PointCloud<pcl::PointXYZI> sampleCloud() {
  pcl::PointCloud<pcl::PointXYZI> c;
  for (int i = 0; i < 50; ++i) {
    pcl::PointXYZI p;
    p.x = 0.5f * i;
    p.y = -0.25f * i;
    p.z = 1.0f + 0.01f * i;
    p.intensity = 0.02f * i;
    c.push_back(p);
  }
  return c;
}
}  // namespace

TEST(ScanIO, ReadsPcdAndPlyWithIntensity) {
  TempDir dir;
  const auto cloud = sampleCloud();
  pcl::io::savePCDFileBinary(dir.file("a.pcd"), cloud);
  pcl::io::savePLYFileBinary(dir.file("b.ply"), cloud);
  for (const auto& name : {"a.pcd", "b.ply"}) {
    const pcl_pwclo::Scan s = pcl_pwclo::readScanFile(dir.file(name));
    ASSERT_EQ(s.rows(), 50) << name;
    for (int i = 0; i < 50; ++i) {
      EXPECT_EQ(s(i, 0), cloud[i].x);
      EXPECT_EQ(s(i, 1), cloud[i].y);
      EXPECT_EQ(s(i, 2), cloud[i].z);
      EXPECT_EQ(s(i, 3), cloud[i].intensity);
    }
  }
}

TEST(ScanIO, XyzOnlyCloudHasZeroReflectance) {
  TempDir dir;
  pcl::PointCloud<pcl::PointXYZ> c;
  c.push_back({1, 2, 3});
  pcl::io::savePCDFileASCII(dir.file("xyz.pcd"), c);
  const pcl_pwclo::Scan s = pcl_pwclo::readScanFile(dir.file("xyz.pcd"));
  ASSERT_EQ(s.rows(), 1);
  EXPECT_EQ(s(0, 2), 3.0f);
  EXPECT_EQ(s(0, 3), 0.0f);
}

TEST(ScanIO, FolderOfMixedFormatsSortedByName) {
  TempDir dir;
  const auto cloud = sampleCloud();
  pcl::io::savePCDFileBinary(dir.file("000001.pcd"), cloud);
  pcl::io::savePLYFileBinary(dir.file("000002.ply"), cloud);
  pcl_pwclo::Scan bin(3, 4);
  bin.setOnes();
  pcl_pwclo::writeVelodyneBin(dir.file("000000.bin"), bin);
  auto folder = pcl_pwclo::makeScanFolder(dir.path());
  ASSERT_EQ(folder->size(), 3u);
  EXPECT_EQ(folder->scan(0).rows(), 3);
  EXPECT_EQ(folder->scan(1).rows(), 50);
  EXPECT_EQ(folder->scan(2).rows(), 50);
}

TEST(ScanIO, BadInput) {
  TempDir dir;
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(dir.file("none.pcd")), "file not found");
  pcl_pwclo::test_util::writeText(dir.file("junk.pcd"), "this is not a point cloud\n");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(dir.file("junk.pcd")),
                     "junk.pcd: line 1 of the PCD header starts with 'this', not a PCD keyword");
  pcl_pwclo::test_util::writeText(dir.file("junk.ply"), "this is not a point cloud\n");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(dir.file("junk.ply")), "junk.ply: cannot parse");
  pcl_pwclo::test_util::writeText(dir.file("half.pcd"),
                                  "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                  "COUNT 1 1 1\nWIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA binary\nabc");
  // Refused before PCL reads it: 10 binary points of 12 bytes do not fit (test_scan_io_hostile.cpp).
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(dir.file("half.pcd")), "half.pcd: the PCD header declares 10 x 1 points");
  pcl_pwclo::test_util::writeText(dir.file("x.xyz"), "1 2 3\n");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(dir.file("x.xyz")), "unsupported scan format");
}
