// Hostile PCD / PLY headers through readScanFile (issue 9): point counts that the file cannot
// hold (PCL would allocate WIDTH x HEIGHT x point size, or one record per declared PLY element,
// before reading a byte: 10^9 points = 16 GB), an overflowing WIDTH x HEIGHT, and scans under
// paths with spaces and unicode. Each is a pcl_pwclo::Error naming the path, or the scan.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include "pcl_pwclo/io/scan_io.h"
#include "test_util.h"

namespace {
std::string pcdHeader(const std::string& width, const std::string& height, const std::string& data,
                      const std::string& points = "") {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH " + width +
         "\nHEIGHT " + height + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         (points.empty() ? std::to_string(std::stoull(width) * std::stoull(height)) : points) + "\nDATA " + data + "\n";
}
}  // namespace

// Also a memory check: this test ran with 17.8 GB peak RSS before the header was read by us.
TEST(ScanIOHostile, PcdHeaderWithMorePointsThanTheFileHolds) {
  pcl_pwclo::test_util::TempDir dir;
  for (const std::string data : {"ascii", "binary", "binary_compressed"}) {
    SCOPED_TRACE(data);
    const std::string path = dir.file("huge_" + data + ".pcd");
    pcl_pwclo::test_util::writeText(path, pcdHeader("1000000000", "1", data) + "1 2 3 4\n");
    EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(path),
                       "huge_" + data + ".pcd: the PCD header declares 1000000000 x 1 points");
    // Refused before PCL's readHeader, which allocates POINTS x 16 bytes (16 GB here) itself.
  }
  // POINTS -1 (4294967295 in PCL's unsigned parse): refused as well.
  const std::string negative = dir.file("negative.pcd");
  pcl_pwclo::test_util::writeText(negative, pcdHeader("1", "1", "ascii", "-1") + "1 2 3 4\n");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(negative), "(POINTS 4294967295)");
  // No DATA line (fuzz_scan_file crash 36e943dc: PCL's readHeader still allocated POINTS x size).
  const std::string no_data = dir.file("no-data.pcd");
  pcl_pwclo::test_util::writeText(no_data,
                                  "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nPOINTS 1777777777777\n");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(no_data), "(POINTS 1777777777777)");
  // 65536 x 65536 = 2^32 points: 0 in PCL's 32-bit arithmetic, caught in 64 bits.
  const std::string path = dir.file("overflow.pcd");
  pcl_pwclo::test_util::writeText(path, pcdHeader("65536", "65536", "binary", "0") + std::string(64, '\0'));
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(path), "65536 x 65536 points (POINTS 0) of 16 bytes");
  // One binary point short: refused before PCL reads past the end.
  const std::string short_path = dir.file("short.pcd");
  pcl_pwclo::test_util::writeText(short_path, pcdHeader("3", "1", "binary") + std::string(2 * 16, '\0'));
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(short_path), "short.pcd");
}

// A PCD header that PCL 1.13 would misread: a line that is no keyword (here "SIZd...", which
// left fuzz_scan_file crash c55e2c68 with no points and PCL's &cloud[0] on an empty cloud), a
// second FIELDS line after a "POINTSIZE" one (crash 0bd117f7: PCL matches keywords by prefix, and
// that header corrupted the heap), SIZE / TYPE / COUNT lines of another length than FIELDS, no
// TYPE or a TYPE of another size, ascii data lines that are not the header's values:
// an error naming the file and the line. A well-formed PCD of zero points is an empty scan.
TEST(ScanIOHostile, MalformedPcdHeadersAreErrorsAndZeroPointsAnEmptyScan) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string path = dir.file("fuzz-c55e2c68.pcd");
  pcl_pwclo::test_util::writeText(
      path,
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZd Data file "
      "format\nVERSION 0.7\nFIELDS IDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
      "1 2 3 0.5\n-4 5.5 0.25 0\n10 -20 1.5 1\n");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(path),
                     "fuzz-c55e2c68.pcd: line 4 of the PCD header starts with 'SIZd', not a PCD keyword");
  const std::string heap = dir.file("fuzz-0bd117f7.pcd");
  pcl_pwclo::test_util::writeText(
      heap, std::string("# .P ;;;\xff\xff\xff;;; 1\0)l`RSO5.v7p\nFIELDSy z in\x80tensity\nPOINTSIZE? 1 N 5.7p\n"
                        "FIELDSy\x82\x82\x82"
                        "0# .PC> v1.7) z iR?",
                        99));
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(heap),
                     "fuzz-0bd117f7.pcd: line 2 of the PCD header starts with 'FIELDSy', not a PCD keyword");
  const std::string twice = dir.file("twice.pcd");
  pcl_pwclo::test_util::writeText(
      twice,
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nPOINTS 1\nFIELDS x y z intensity\nDATA ascii\n1 2 3\n");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(twice), "twice.pcd: the PCD header has a second FIELDS line (line 6)");
  const std::string types = dir.file("types.pcd");
  pcl_pwclo::test_util::writeText(
      types,
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
      "POINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(types),
                     "types.pcd: the PCD header's TYPE line has 2 entries for 3 FIELDS");
  // No TYPE line and a 1-byte z (crash 700e54e9: PCL wrote 4-byte floats into it, past the
  // last point); a float of 1 byte.
  const std::string no_type = dir.file("fuzz-700e54e9.pcd");
  pcl_pwclo::test_util::writeText(
      no_type,
      "# .PCD SION 0.7\nFIELDS x y z\nSIZE 4 4  1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
      "1 2 3\n-4 5.5 0.25\n10 -20 1.5\n");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(no_type), "fuzz-700e54e9.pcd: the PCD header has no TYPE line");
  const std::string float1 = dir.file("float1.pcd");
  pcl_pwclo::test_util::writeText(
      float1,
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 1\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\n"
      "HEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(float1), "float1.pcd: the PCD header's field 3 has TYPE 'F' and SIZE 1");
  // Ascii data lines that are not the header's values (crash 90aedfd9: PCL wrote past the cloud
  // for a data line "SIZE 5 4 4 4"), or fewer values than the fields.
  const std::string words = dir.file("fuzz-90aedfd9.pcd");
  pcl_pwclo::test_util::writeText(
      words, pcdHeader("3", "1", "ascii") + "SIZE 5 4 4 4\nTYPE F F F F\nCOUN4 5.5 0.25 0\n10 -20 1.5 1\n");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(words),
                     "fuzz-90aedfd9.pcd: line 12 (ascii data line 1) holds something other than numbers");
  const std::string short_line = dir.file("short-line.pcd");
  pcl_pwclo::test_util::writeText(short_line, pcdHeader("2", "1", "ascii") + "1 2 3 4\n\n5 6 7\n");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(short_line),
                     "short-line.pcd: line 14 (ascii data line 3) has 3 values; the header's FIELDS and COUNT give 4");
  // No FIELDS line: PCL's header is refused, said once (not wrapped in a second "cannot parse").
  const std::string no_fields = dir.file("no-fields.pcd");
  pcl_pwclo::test_util::writeText(no_fields, "# .PCD v0.7\nSIZE\nDATA ascii\n");
  try {
    pcl_pwclo::readScanFile(no_fields);
    ADD_FAILURE() << "no error for " << no_fields;
  } catch (const pcl_pwclo::Error& e) {
    EXPECT_EQ(std::string(e.what()), no_fields +
                                         ": cannot parse the .pcd file (no valid PCD header with FIELDS); "
                                         "the file is corrupt or not a point cloud");
  }
  // A well-formed PCD of zero points: an empty scan.
  pcl_pwclo::test_util::writeText(dir.file("zero.pcd"), pcdHeader("0", "1", "ascii"));
  const auto zero = pcl_pwclo::readScanFile(dir.file("zero.pcd"));
  EXPECT_EQ(zero.rows(), 0);
  EXPECT_EQ(zero.cols(), 4);
}

// Field sizes that disagree with the type (fuzz_scan_file crash 2a1776ee: "SIZE 1 0 0 0" made
// fromPCLPointCloud2 copy 4 bytes out of 1-byte points, a heap overflow) and 64-bit x y z (PCL
// would leave them 0): a clear error.
TEST(ScanIOHostile, FieldsThatAreNotFloatsInsideThePoint) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string overflow = dir.file("fuzz-2a1776ee.pcd");
  std::string body =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 1 0 0 0\n"
      "POINTS 3\nDATA binary\n";
  body += std::string(
      "\x00\x00\x80\x3f\x00\x00\x00\x40\x00\x00\x00\x00\x20\x41\x00\x00\xa0\xc1\x00\x00\xc0\x3f\x00\x00\x80\x3f", 26);
  pcl_pwclo::test_util::writeText(overflow, body);
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(overflow), "fuzz-2a1776ee.pcd: the PCD header's SIZE of field 2 is 0");
  // 1-byte fields of the format's sizes pass the header check; x y z are still not floats.
  const std::string bytes = dir.file("bytes.pcd");
  pcl_pwclo::test_util::writeText(
      bytes,
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 1 1 1\nTYPE U U U\nCOUNT 1 1 1\nWIDTH 2\n"
      "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n\x01\x02\x03\x04\x05\x06");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(bytes), "bytes.pcd: x, y and z must be 32-bit float fields");
  const std::string doubles = dir.file("double.pcd");
  pcl_pwclo::test_util::writeText(
      doubles,
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1.5 2.5 3.5\n");
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(doubles), "double.pcd: x, y and z must be 32-bit float fields");
  // A uint8 intensity is not used (reflectance 0); x y z still read.
  const std::string u8 = dir.file("u8.pcd");
  pcl_pwclo::test_util::writeText(
      u8,
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 1\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 1\n"
      "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1.5 2.5 3.5 200\n");
  const auto scan = pcl_pwclo::readScanFile(u8);
  ASSERT_EQ(scan.rows(), 1);
  EXPECT_EQ(scan.row(0), Eigen::RowVector4f(1.5f, 2.5f, 3.5f, 0.0f));
}

// A field SIZE outside 1, 2, 4, 8 (fuzz_scan_file oom 7ec3048c, found by CI: 3 ascii points of
// "SIZE 4 4 77777777774" made PCL's readHeader allocate 6.4 GB) and an ascii file with fewer
// bytes than values (COUNT 1000000000 of one field): refused before PCL, within a small memory bound.
TEST(ScanIOHostile, PcdFieldSizesAndCountsThatTheFileCannotHold) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string points =
      "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n1 2 3\n-4 5.5 0.25\n1 -20 1.5\n";
  const std::string huge = dir.file("fuzz-7ec3048c.pcd");
  pcl_pwclo::test_util::writeText(
      huge, "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 77777777774\nTYPE F F F\nCOUNT 2 1 1\n" + points);
  pcl_pwclo::test_util::resetPeakMemory();
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(huge),
                     "fuzz-7ec3048c.pcd: the PCD header's SIZE of field 3 is 77777777774");
  const std::string three = dir.file("three.pcd");
  pcl_pwclo::test_util::writeText(
      three, "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nCOUNT 1 1 1\n" + points);
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(three),
                     "three.pcd: the PCD header's SIZE of field 3 is 3; a PCD field is 1, 2, 4 or 8 bytes");
  const std::string counts = dir.file("counts.pcd");
  pcl_pwclo::test_util::writeText(
      counts, "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 100000000\n" + points);
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(counts),
                     "counts.pcd: the PCD header declares 3 x 1 points (POINTS 3) of 400000008 bytes");
  EXPECT_LT(pcl_pwclo::test_util::peakMemoryMiB(), 1024.0);
  // The same points with the format's sizes: read.
  const std::string good = dir.file("good.pcd");
  pcl_pwclo::test_util::writeText(
      good, "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n" + points);
  const auto scan = pcl_pwclo::readScanFile(good);
  ASSERT_EQ(scan.rows(), 3);
  EXPECT_EQ(scan.row(2), Eigen::RowVector4f(1.0f, -20.0f, 1.5f, 0.0f));
}

TEST(ScanIOHostile, PlyHeaderWithMoreElementsThanTheFileHolds) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string path = dir.file("huge.ply");
  pcl_pwclo::test_util::writeText(path,
                                  "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\n"
                                  "property float y\nproperty float z\nend_header\n" +
                                      std::string(12, '\0'));
  EXPECT_PWCLO_ERROR(pcl_pwclo::readScanFile(path), "huge.ply: the PLY header declares 1000000000 'vertex' elements");
  // An exact, small PLY still reads.
  const std::string ok = dir.file("ok.ply");
  pcl::PointCloud<pcl::PointXYZI> cloud;
  cloud.push_back(pcl::PointXYZI(1.5f));
  cloud[0].x = 1;
  cloud[0].y = 2;
  cloud[0].z = 3;
  pcl::io::savePLYFileBinary(ok, cloud);
  const auto scan = pcl_pwclo::readScanFile(ok);
  ASSERT_EQ(scan.rows(), 1);
  EXPECT_EQ(scan(0, 2), 3.0f);
  EXPECT_EQ(scan(0, 3), 1.5f);
}

// PCL's writers and readers take the path as bytes: spaces and UTF-8 work for .pcd, .ply, .bin.
TEST(ScanIOHostile, PathsWithSpacesAndUnicode) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string folder = dir.file("scans \xE2\x80\x94 r\xC3\xA9sum\xC3\xA9 \xE6\x89\xAB\xE6\x8F\x8F");
  std::filesystem::create_directories(folder);
  pcl::PointCloud<pcl::PointXYZI> cloud;
  for (int i = 0; i < 5; ++i) {
    pcl::PointXYZI p(0.1f * float(i));
    p.x = float(i);
    p.y = -float(i);
    p.z = 0.5f;
    cloud.push_back(p);
  }
  pcl::io::savePCDFileBinary(folder + "/000000 a.pcd", cloud);
  pcl::io::savePLYFileASCII(folder + "/000001 \xC3\xB6.ply", cloud);
  for (const std::string name : {"/000000 a.pcd", "/000001 \xC3\xB6.ply"}) {
    const auto scan = pcl_pwclo::readScanFile(folder + name);
    ASSERT_EQ(scan.rows(), 5) << name;
    EXPECT_EQ(scan(4, 1), -4.0f) << name;
    EXPECT_NEAR(scan(4, 3), 0.4f, 1e-6) << name;
  }
  const auto seq = pcl_pwclo::makeScanFolder(folder);
  EXPECT_EQ(seq->size(), 2u);
}
