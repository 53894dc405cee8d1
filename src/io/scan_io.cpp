#include "pcl_pwclo/io/scan_io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/file_io.h"

namespace pcl_pwclo {
namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool hasField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  return std::any_of(blob.fields.begin(), blob.fields.end(),
                     [&](const pcl::PCLPointField& f) { return f.name == name; });
}

/// A field fromPCLPointCloud2 may copy as one float: FLOAT32, inside the point. (PCL copies
/// 4 bytes at the field's offset whatever its SIZE says: "SIZE 1" for x read past the buffer,
/// found by fuzz_scan_file; a FLOAT64 x would silently be 0.)
bool isFloatField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  return std::any_of(blob.fields.begin(), blob.fields.end(), [&](const pcl::PCLPointField& f) {
    return f.name == name && f.datatype == pcl::PCLPointField::FLOAT32 && f.count >= 1 &&
           std::uint64_t{f.offset} + 4 <= blob.point_step;
  });
}

/// "%.0f" of a count (a header may declare 1e30 elements).
std::string count(double n) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f", n);
  return buf;
}

/// The element counts a PLY header declares ("element vertex 1000000000" would make PCL allocate
/// for them before reading a byte): each element takes at least one byte of the file.
void checkPlyCounts(const std::string& path, std::uintmax_t file_size) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  while (std::getline(in, line)) {  // to the header's end (memory: one line, at most the file)
    if (line.rfind("end_header", 0) == 0) return;
    std::istringstream words(line);
    std::string keyword, name;
    double elements = 0;
    if (words >> keyword >> name >> elements && keyword == "element" && !(elements <= double(file_size))) {
      throw pwclo::Error(path + ": the PLY header declares " + count(elements) + " '" + name +
                         "' elements, but the file " + "has only " + std::to_string(file_size) +
                         " bytes; the file is corrupt or truncated");
    }
  }
}

/// The ascii data of a PCD file, after its header (`header_lines` lines, already read from `in`):
/// every non-empty line holds the header's number of values, each a number. PCL 1.13 wrote past
/// the cloud's buffer for a data line "SIZE 5 4 4 4" (a word, then more values than fields;
/// fuzz_scan_file crash 90aedfd9 under glibc's checking allocator). One line in memory at a time.
template <typename Corrupt>
void checkPcdAsciiData(std::istream& in, int header_lines, double values, const Corrupt& corrupt) {
  std::string line;
  std::vector<double> numbers;
  for (int data_line = 1; std::getline(in, line); ++data_line) {
    const std::string where =
        "line " + std::to_string(header_lines + data_line) + " (ascii data line " + std::to_string(data_line) + ")";
    if (!pwclo::parseNumbers(line, numbers)) throw corrupt(where + " holds something other than numbers");
    if (!numbers.empty() && double(numbers.size()) != values) {
      throw corrupt(where + " has " + std::to_string(numbers.size()) + " values; the header's FIELDS and COUNT give " +
                    count(values));
    }
  }
}

/// A PCD header, checked before PCL 1.13 sees it: its readHeader matches keywords by prefix
/// ("POINTSIZE" is POINTS, "FIELDSy" is FIELDS), takes repeated ones, and allocates (and
/// zero-fills) POINTS x point size bytes at once. Malformed headers so read corrupted the heap
/// (fuzz_scan_file crash 0bd117f7: a second "FIELDS..." line after "POINTS..."; found with
/// glibc's checking allocator, PCL is not instrumented), "POINTS 1000000000" cost 16 GB and 3
/// points with "SIZE 4 4 77777777774" 6.4 GB (oom 7ec3048c, found in CI). So: every line is a
/// comment or one exact keyword, each at most once; FIELDS, SIZE, TYPE (and COUNT) agree in
/// length; a field is 1, 2, 4 or 8 bytes of a TYPE that has that size (the PCD format); the
/// points fit the file: ascii takes >= 1 byte a value, binary the point size, compressed (LZF)
/// >= 1/128 of it; and ascii data is the header's numbers (checkPcdAsciiData).
void checkPcdHeader(const std::string& path, std::uintmax_t file_size) {
  static const std::vector<std::string> keywords{"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                                 "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  const auto corrupt = [&](const std::string& what) {
    return pwclo::Error(path + ": " + what + "; the file is corrupt or not a PCD file");
  };
  std::ifstream in(path, std::ios::binary);
  std::string line, key, type;
  double width = 1, height = 1, points = 0, point_bytes = 0, values = 0;
  std::map<std::string, std::size_t> entries;  // keyword -> number of values on its line
  std::vector<double> sizes, counts;
  std::vector<std::string> types;
  // PCL reads these into 32-bit unsigned integers, where "-1" becomes 4294967295.
  const auto wrap = [](double v) { return v < 0 ? v + 4294967296.0 : v; };
  int number = 0;                   // header lines read
  while (std::getline(in, line)) {  // to DATA (memory: one line, at most the file)
    ++number;
    std::istringstream words(line);
    if (!(words >> key) || key[0] == '#') continue;
    if (std::find(keywords.begin(), keywords.end(), key) == keywords.end()) {
      throw corrupt(
          "line " + std::to_string(number) + " of the PCD header starts with '" + key.substr(0, 40) +
          "', not a PCD keyword (VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA)");
    }
    if (entries.count(key))
      throw corrupt("the PCD header has a second " + key + " line (line " + std::to_string(number) + ")");
    std::vector<std::string> rest;
    for (std::string w; words >> w;) rest.push_back(w);
    entries[key] = rest.size();
    const auto number_at = [&](std::size_t i) {
      double v = 0;
      return i < rest.size() && (std::istringstream(rest[i]) >> v) ? wrap(v) : 0.0;
    };
    if (key == "TYPE") {
      types = rest;
    } else if (key == "SIZE" || key == "COUNT") {
      auto& v = key == "SIZE" ? sizes : counts;
      for (std::size_t i = 0; i < rest.size(); ++i) v.push_back(number_at(i));
    } else if (key == "WIDTH") {
      width = number_at(0);
    } else if (key == "HEIGHT") {
      height = number_at(0);
    } else if (key == "POINTS") {
      points = number_at(0);
    } else if (key == "DATA") {
      type = rest.empty() ? "" : rest[0];
      break;
    }
  }
  // (find, not operator[]: a lookup must not add a FIELDS line that the checks below then see)
  const auto fields = entries.find("FIELDS");
  const std::size_t nr_fields = fields == entries.end() ? 0 : fields->second;
  for (const char* k : {"SIZE", "TYPE", "COUNT"}) {
    const auto it = entries.find(k);
    if (it != entries.end() && it->second != nr_fields) {
      throw corrupt("the PCD header's " + std::string(k) + " line has " + std::to_string(it->second) + " entries for " +
                    std::to_string(nr_fields) + " FIELDS");
    }
  }
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    if (sizes[i] != 1 && sizes[i] != 2 && sizes[i] != 4 && sizes[i] != 8) {
      throw corrupt("the PCD header's SIZE of field " + std::to_string(i + 1) + " is " + count(sizes[i]) +
                    "; a PCD field is 1, 2, 4 or 8 bytes");
    }
    const double n = i < counts.size() ? counts[i] : 1.0;
    point_bytes += sizes[i] * n;
    values += n;
  }
  // Also without a DATA line (PCL's readHeader allocates for POINTS all the same; fuzz_scan_file
  // crash 36e943dc): then the ascii rule.
  const double declared = std::max(points, width * height);
  const double bytes = declared * std::max(point_bytes, 1.0);
  const double size = double(file_size);
  const bool ascii = type != "binary" && type != "binary_compressed";  // as PCL: any other DATA is ascii
  const bool fits = ascii ? declared * std::max(values, 1.0) <= size : bytes <= (type == "binary" ? 1.0 : 128.0) * size;
  if (!fits) {
    throw pwclo::Error(path + ": the PCD header declares " + count(width) + " x " + count(height) + " points (POINTS " +
                       count(points) + ") of " + count(point_bytes) + " bytes, more than the file's " +
                       std::to_string(file_size) + " bytes hold; the file is corrupt or truncated");
  }
  // Each field's TYPE agrees with its SIZE: without a TYPE line PCL 1.13 reads ascii values as
  // 4-byte floats into fields of any SIZE ("SIZE 4 4 1", no TYPE: 3 bytes past the last point,
  // fuzz_scan_file crash 700e54e9 under glibc's checking allocator).
  if (fields != entries.end() && !entries.count("TYPE")) throw corrupt("the PCD header has no TYPE line");
  for (std::size_t i = 0; i < types.size() && i < sizes.size(); ++i) {
    const bool ok = types[i] == "F" ? (sizes[i] == 4 || sizes[i] == 8) : (types[i] == "I" || types[i] == "U");
    if (!ok) {
      throw corrupt("the PCD header's field " + std::to_string(i + 1) + " has TYPE '" + types[i].substr(0, 8) +
                    "' and SIZE " + count(sizes[i]) + " (TYPE F has SIZE 4 or 8, I and U 1, 2, 4 or 8)");
    }
  }
  // Ascii data (the rest of the stream): see checkPcdAsciiData.
  if (entries.count("DATA") && ascii) checkPcdAsciiData(in, number, values, corrupt);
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

  // Before PCL sees the file: its header parsers allocate for the declared point counts.
  if (ext == ".pcd") {
    checkPcdHeader(path, std::filesystem::file_size(path));
  } else {
    checkPlyCounts(path, std::filesystem::file_size(path));
  }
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
        throw pwclo::Error(path +
                           ": cannot parse the .pcd file (no valid PCD header with FIELDS); "
                           "the file is corrupt or not a point cloud");
      }
      rc = reader.read(path, blob);
    } else {
      pcl::PLYReader reader;
      rc = reader.read(path, blob);
    }
  } catch (const pwclo::Error&) {
    throw;  // ours, already naming the path (wrapping it again repeated the message)
  } catch (const std::exception& e) {
    throw pwclo::Error(path + ": cannot parse the " + ext + " file (" + e.what() + ")");
  }
  if (rc < 0) throw pwclo::Error(path + ": cannot parse the " + ext + " file (corrupt or not a point cloud)");
  if (!hasField(blob, "x") || !hasField(blob, "y") || !hasField(blob, "z")) {
    throw pwclo::Error(path + ": the cloud has no x, y, z fields");
  }
  if (!isFloatField(blob, "x") || !isFloatField(blob, "y") || !isFloatField(blob, "z")) {
    throw pwclo::Error(path +
                       ": x, y and z must be 32-bit float fields (TYPE F, SIZE 4) inside the point; "
                       "convert the cloud (e.g. pcl_convert_pcd_ascii_binary, or save it as PointXYZ)");
  }
  // fromPCLPointCloud2 trusts width x height x point_step; a reader that returned less data than
  // that would make it read past the buffer.
  if (std::uint64_t{blob.width} * blob.height * blob.point_step > blob.data.size()) {
    throw pwclo::Error(path + ": the cloud's size (" + std::to_string(blob.width) + " x " +
                       std::to_string(blob.height) + " points) does not match its data (" +
                       std::to_string(blob.data.size()) + " bytes); the file is corrupt");
  }
  // No points: an empty scan. (PCL 1.13's fromPCLPointCloud2 takes &cloud[0] of an empty cloud,
  // undefined behaviour that UBSan reports; found by fuzz_scan_file.)
  if (std::uint64_t{blob.width} * blob.height == 0) return pwclo::Scan(0, 4);
  pwclo::Scan scan;
  // An intensity of another type (uint8 / uint16 in some drivers' files) is not used: reflectance 0.
  if (isFloatField(blob, "intensity")) {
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
  for (Eigen::Index i = 0; i < scan.rows(); ++i)
    (*cloud)[std::size_t(i)] = pcl::PointXYZ(scan(i, 0), scan(i, 1), scan(i, 2));
  cloud->is_dense = false;
  return cloud;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr loadCloudXYZ(const std::string& path) {
  return toCloudXYZ(readScanFile(path));
}

std::unique_ptr<pwclo::ScanFolder> makeScanFolder(const std::string& folder) {
  return std::make_unique<pwclo::ScanFolder>(folder, std::vector<std::string>{".bin", ".pcd", ".ply"}, readScanFile);
}

}  // namespace pcl_pwclo
