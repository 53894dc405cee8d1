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
      throw pcl_pwclo::Error(path + ": the PLY header declares " + count(elements) + " '" + name +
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
    if (!pcl_pwclo::parseNumbers(line, numbers)) throw corrupt(where + " holds something other than numbers");
    if (!numbers.empty() && double(numbers.size()) != values) {
      throw corrupt(where + " has " + std::to_string(numbers.size()) + " values; the header's FIELDS and COUNT give " +
                    count(values));
    }
  }
}

/// What checkPcdHeader reads of a PCD header: its lines up to DATA.
struct PcdHeader {
  double width = 1, height = 1, points = 0;
  std::map<std::string, std::size_t> entries;  // keyword -> number of values on its line
  std::vector<double> sizes, counts;
  std::vector<std::string> types;
  std::string type;  // DATA's
  int lines = 0;     // header lines read
};

/// The bytes and the values of one point, from SIZE and COUNT.
struct PcdPointSize {
  double bytes = 0, values = 0;
};

/// The error for a malformed PCD file.
pcl_pwclo::Error pcdCorrupt(const std::string& path, const std::string& what) {
  return pcl_pwclo::Error(path + ": " + what + "; the file is corrupt or not a PCD file");
}

/// Value i of a header line as PCL reads it, 0 when absent or not a number.
double pcdNumberAt(const std::vector<std::string>& rest, std::size_t i) {
  // PCL reads these into 32-bit unsigned integers, where "-1" becomes 4294967295.
  const auto wrap = [](double v) { return v < 0 ? v + 4294967296.0 : v; };
  double v = 0;
  return i < rest.size() && (std::istringstream(rest[i]) >> v) ? wrap(v) : 0.0;
}

/// Takes the values `rest` of a header line with keyword `key` into `h`; true at DATA, the
/// header's last line.
bool recordPcdLine(PcdHeader& h, const std::string& key, const std::vector<std::string>& rest) {
  h.entries[key] = rest.size();
  if (key == "TYPE") {
    h.types = rest;
  } else if (key == "SIZE" || key == "COUNT") {
    auto& v = key == "SIZE" ? h.sizes : h.counts;
    for (std::size_t i = 0; i < rest.size(); ++i) v.push_back(pcdNumberAt(rest, i));
  } else if (key == "WIDTH") {
    h.width = pcdNumberAt(rest, 0);
  } else if (key == "HEIGHT") {
    h.height = pcdNumberAt(rest, 0);
  } else if (key == "POINTS") {
    h.points = pcdNumberAt(rest, 0);
  } else if (key == "DATA") {
    h.type = rest.empty() ? "" : rest[0];
    return true;
  }
  return false;
}

/// Reads the header lines of `in`, to DATA: every line is a comment or one exact keyword, each
/// at most once.
PcdHeader readPcdHeader(std::istream& in, const std::string& path) {
  static const std::vector<std::string> keywords{"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                                 "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  PcdHeader h;
  std::string line, key;
  while (std::getline(in, line)) {  // to DATA (memory: one line, at most the file)
    ++h.lines;
    std::istringstream words(line);
    if (!(words >> key) || key[0] == '#') continue;
    if (std::find(keywords.begin(), keywords.end(), key) == keywords.end()) {
      throw pcdCorrupt(
          path,
          "line " + std::to_string(h.lines) + " of the PCD header starts with '" + key.substr(0, 40) +
              "', not a PCD keyword (VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA)");
    }
    if (h.entries.count(key))
      throw pcdCorrupt(path, "the PCD header has a second " + key + " line (line " + std::to_string(h.lines) + ")");
    std::vector<std::string> rest;
    for (std::string w; words >> w;) rest.push_back(w);
    if (recordPcdLine(h, key, rest)) break;
  }
  return h;
}

/// FIELDS, SIZE, TYPE (and COUNT) agree in length.
void checkPcdFieldLists(const PcdHeader& h, const std::string& path) {
  // (find, not operator[]: a lookup must not add a FIELDS line that the checks below then see)
  const auto fields = h.entries.find("FIELDS");
  const std::size_t nr_fields = fields == h.entries.end() ? 0 : fields->second;
  for (const char* k : {"SIZE", "TYPE", "COUNT"}) {
    const auto it = h.entries.find(k);
    if (it != h.entries.end() && it->second != nr_fields) {
      throw pcdCorrupt(path, "the PCD header's " + std::string(k) + " line has " + std::to_string(it->second) +
                                 " entries for " + std::to_string(nr_fields) + " FIELDS");
    }
  }
}

/// The size of a point: a field is 1, 2, 4 or 8 bytes (the PCD format), COUNT times.
PcdPointSize pcdPointSize(const PcdHeader& h, const std::string& path) {
  PcdPointSize point;
  for (std::size_t i = 0; i < h.sizes.size(); ++i) {
    if (h.sizes[i] != 1 && h.sizes[i] != 2 && h.sizes[i] != 4 && h.sizes[i] != 8) {
      throw pcdCorrupt(path, "the PCD header's SIZE of field " + std::to_string(i + 1) + " is " + count(h.sizes[i]) +
                                 "; a PCD field is 1, 2, 4 or 8 bytes");
    }
    const double n = i < h.counts.size() ? h.counts[i] : 1.0;
    point.bytes += h.sizes[i] * n;
    point.values += n;
  }
  return point;
}

/// Whether the data is ascii.
bool isAsciiPcd(const PcdHeader& h) {
  return h.type != "binary" && h.type != "binary_compressed";  // as PCL: any other DATA is ascii
}

/// The points fit the file: ascii takes >= 1 byte a value, binary the point size, compressed
/// (LZF) >= 1/128 of it.
void checkPcdPointsFit(const PcdHeader& h, const PcdPointSize& point, const std::string& path,
                       std::uintmax_t file_size) {
  // Also without a DATA line (PCL's readHeader allocates for POINTS all the same; fuzz_scan_file
  // crash 36e943dc): then the ascii rule.
  const double declared = std::max(h.points, h.width * h.height);
  const double bytes = declared * std::max(point.bytes, 1.0);
  const double size = double(file_size);
  const bool fits = isAsciiPcd(h) ? declared * std::max(point.values, 1.0) <= size
                                  : bytes <= (h.type == "binary" ? 1.0 : 128.0) * size;
  if (!fits) {
    throw pcl_pwclo::Error(path + ": the PCD header declares " + count(h.width) + " x " + count(h.height) +
                           " points (POINTS " + count(h.points) + ") of " + count(point.bytes) +
                           " bytes, more than the file's " + std::to_string(file_size) +
                           " bytes hold; the file is corrupt or truncated");
  }
}

/// Each field's TYPE agrees with its SIZE: without a TYPE line PCL 1.13 reads ascii values as
/// 4-byte floats into fields of any SIZE ("SIZE 4 4 1", no TYPE: 3 bytes past the last point,
/// fuzz_scan_file crash 700e54e9 under glibc's checking allocator).
void checkPcdTypes(const PcdHeader& h, const std::string& path) {
  if (h.entries.count("FIELDS") && !h.entries.count("TYPE")) throw pcdCorrupt(path, "the PCD header has no TYPE line");
  for (std::size_t i = 0; i < h.types.size() && i < h.sizes.size(); ++i) {
    const bool ok = h.types[i] == "F" ? (h.sizes[i] == 4 || h.sizes[i] == 8) : (h.types[i] == "I" || h.types[i] == "U");
    if (!ok) {
      throw pcdCorrupt(path, "the PCD header's field " + std::to_string(i + 1) + " has TYPE '" +
                                 h.types[i].substr(0, 8) + "' and SIZE " + count(h.sizes[i]) +
                                 " (TYPE F has SIZE 4 or 8, I and U 1, 2, 4 or 8)");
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
  std::ifstream in(path, std::ios::binary);
  const PcdHeader h = readPcdHeader(in, path);
  checkPcdFieldLists(h, path);
  const PcdPointSize point = pcdPointSize(h, path);
  checkPcdPointsFit(h, point, path, file_size);
  checkPcdTypes(h, path);
  // Ascii data (the rest of the stream): see checkPcdAsciiData.
  const auto corrupt = [&](const std::string& what) { return pcdCorrupt(path, what); };
  if (h.entries.count("DATA") && isAsciiPcd(h)) checkPcdAsciiData(in, h.lines, point.values, corrupt);
}

/// Reads a .pcd file into `blob`; PCL's return code.
int readPcdBlob(const std::string& path, pcl::PCLPointCloud2& blob) {
  // PCL 1.13's PCDReader::read crashes on a file whose header has no FIELDS (any text file):
  // check the header first.
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 header;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_idx = 0;
  if (reader.readHeader(path, header, origin, orientation, version, data_type, data_idx) < 0 || header.fields.empty()) {
    throw pcl_pwclo::Error(path +
                           ": cannot parse the .pcd file (no valid PCD header with FIELDS); "
                           "the file is corrupt or not a point cloud");
  }
  return reader.read(path, blob);
}

/// The cloud of a .pcd or .ply file (`ext`), read by PCL; its failures name the path.
pcl::PCLPointCloud2 readCloudBlob(const std::string& path, const std::string& ext) {
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  try {
    if (ext == ".pcd") {
      rc = readPcdBlob(path, blob);
    } else {
      pcl::PLYReader reader;
      rc = reader.read(path, blob);
    }
  } catch (const pcl_pwclo::Error&) {
    throw;  // ours, already naming the path (wrapping it again repeated the message)
  } catch (const std::exception& e) {
    throw pcl_pwclo::Error(path + ": cannot parse the " + ext + " file (" + e.what() + ")");
  }
  if (rc < 0) throw pcl_pwclo::Error(path + ": cannot parse the " + ext + " file (corrupt or not a point cloud)");
  return blob;
}

/// The cloud has 32-bit float x, y, z fields and the data its size says.
void checkXyzCloud(const pcl::PCLPointCloud2& blob, const std::string& path) {
  if (!hasField(blob, "x") || !hasField(blob, "y") || !hasField(blob, "z")) {
    throw pcl_pwclo::Error(path + ": the cloud has no x, y, z fields");
  }
  if (!isFloatField(blob, "x") || !isFloatField(blob, "y") || !isFloatField(blob, "z")) {
    throw pcl_pwclo::Error(path +
                           ": x, y and z must be 32-bit float fields (TYPE F, SIZE 4) inside the point; "
                           "convert the cloud (e.g. pcl_convert_pcd_ascii_binary, or save it as PointXYZ)");
  }
  // fromPCLPointCloud2 trusts width x height x point_step; a reader that returned less data than
  // that would make it read past the buffer.
  if (std::uint64_t{blob.width} * blob.height * blob.point_step > blob.data.size()) {
    throw pcl_pwclo::Error(path + ": the cloud's size (" + std::to_string(blob.width) + " x " +
                           std::to_string(blob.height) + " points) does not match its data (" +
                           std::to_string(blob.data.size()) + " bytes); the file is corrupt");
  }
}

/// The points of a checked cloud as a scan: x, y, z, intensity.
pcl_pwclo::Scan scanOfCloud(const pcl::PCLPointCloud2& blob) {
  // No points: an empty scan. (PCL 1.13's fromPCLPointCloud2 takes &cloud[0] of an empty cloud,
  // undefined behaviour that UBSan reports; found by fuzz_scan_file.)
  if (std::uint64_t{blob.width} * blob.height == 0) return pcl_pwclo::Scan(0, 4);
  pcl_pwclo::Scan scan;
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

}  // namespace

pcl_pwclo::Scan readScanFile(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".bin") return pcl_pwclo::readVelodyneBin(path);
  if (ext != ".pcd" && ext != ".ply") {
    throw pcl_pwclo::Error(path + ": unsupported scan format '" + ext + "'; use .bin (KITTI), .pcd or .ply");
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw pcl_pwclo::Error(path + ": file not found (check the path)");

  // Before PCL sees the file: its header parsers allocate for the declared point counts.
  if (ext == ".pcd") {
    checkPcdHeader(path, std::filesystem::file_size(path));
  } else {
    checkPlyCounts(path, std::filesystem::file_size(path));
  }
  const pcl::PCLPointCloud2 blob = readCloudBlob(path, ext);
  checkXyzCloud(blob, path);
  return scanOfCloud(blob);
}

pcl::PointCloud<pcl::PointXYZ>::Ptr toCloudXYZ(const pcl_pwclo::Scan& scan) {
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

std::unique_ptr<pcl_pwclo::ScanFolder> makeScanFolder(const std::string& folder) {
  return std::make_unique<pcl_pwclo::ScanFolder>(folder, std::vector<std::string>{".bin", ".pcd", ".ply"},
                                                 readScanFile);
}

}  // namespace pcl_pwclo
