// PCD, PLY and .bin scans through pcl_pwclo::readScanFile (PCL's readers behind our checks): a
// scan or a pcl_pwclo::Error, never a crash, a hang or an allocation beyond the file's size. The
// first byte picks the extension (PCL reads from a path: the input is written to a file in /tmp).
#include <pcl/console/print.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "fuzz_common.h"
#include "pcl_pwclo/io/scan_io.h"

namespace {
/// Writes the input (less its first byte) to a scratch file whose extension the first byte picks,
/// and reads it back.
void readAsScan(const std::string& input) {
  static const bool quiet_pcl = (pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS), true);
  (void)quiet_pcl;
  if (input.empty()) return;
  static const std::string base = "/tmp/pwclo_fuzz_scan_" + std::to_string(::getpid());
  static const std::string paths[3] = {base + ".pcd", base + ".ply", base + ".bin"};
  const std::string& path = paths[static_cast<unsigned char>(input[0]) % 3];
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(input.data() + 1, static_cast<std::streamsize>(input.size() - 1));
  const pcl_pwclo::Scan scan = pcl_pwclo::readScanFile(path);
  if (scan.cols() != 4) std::abort();
  // A point costs at least one byte of the file (PCD binary_compressed: LZF, at most ~100x).
  if (static_cast<std::size_t>(scan.rows()) > 128 * input.size() + 16) std::abort();
}
}  // namespace

PWCLO_FUZZ_TARGET(readAsScan(input))
