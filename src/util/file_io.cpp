#include "pcl_pwclo/util/file_io.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {
namespace fs = std::filesystem;

std::string readFileBytes(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path + ": file not found (check the path)");
  if (fs::is_directory(path, ec)) throw Error(path + ": is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading (" + std::strerror(errno) + ")");
  std::string bytes;
  const auto size = fs::is_regular_file(path, ec) ? fs::file_size(path, ec) : 0;
  if (size > 0 && !ec) {
    // One allocation of the file's size: peak memory = the file, not 2-3x (docs/robustness.md).
    bytes.resize(static_cast<std::size_t>(size));
    in.read(bytes.data(), static_cast<std::streamsize>(size));
    if (static_cast<std::uintmax_t>(in.gcount()) != size) {
      throw Error(path + ": read " + std::to_string(in.gcount()) + " of " + std::to_string(size) +
                  " bytes (the file changed while it was read, or a read error)");
    }
    return bytes;
  }
  // A pipe, a device (/dev/stdin, <(...)) or a file of no stated size (/proc): read in chunks up to
  // kMaxStreamBytes, so that an endless source such as /dev/zero ends in an error instead of
  // exhausting memory.
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    if (bytes.size() + static_cast<std::size_t>(in.gcount()) > kMaxStreamBytes) {
      throw Error(path + ": not a regular file and longer than " + std::to_string(kMaxStreamBytes >> 20) +
                  " MiB; copy it to a regular file first");
    }
    bytes.append(chunk, static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw Error(path + ": read error");
  return bytes;
}

void writeFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write, bool binary) {
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) {
      throw Error(path + ": cannot create the folder " + target.parent_path().string() + " (" + ec.message() +
                  "); choose a writable output folder");
    }
  }
  // Unique per process and per call: two threads writing the same path never share a temporary.
  static std::atomic<unsigned> counter{0};
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  {
    std::ofstream out(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
    if (!out) {
      throw Error(path + ": cannot write (" + std::strerror(errno) + "); choose a writable output folder");
    }
    try {
      write(out);
    } catch (...) {
      out.close();
      fs::remove(tmp, ec);
      throw;
    }
    // close() flushes the last buffer: a full disk or a file-size limit (EFBIG) shows here.
    out.close();
    if (out.fail()) {
      const int err = errno;
      fs::remove(tmp, ec);
      throw Error(path + ": write failed (" + std::strerror(err) + "; disk full or file too large?); " +
                  "nothing was written and an existing file was left as it was");
    }
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(path + ": cannot move the finished file into place (" + ec.message() + ")");
  }
}

bool parseNumbers(const std::string& line, std::vector<double>& out) {
  // std::from_chars, not strtod: independent of the C locale (a host program's setlocale("de_DE")
  // would make strtod stop at the '.' of "1.5"), 2-3x faster on large pose files, and an embedded
  // NUL is a bad token instead of the silent end of the line.
  out.clear();
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  const char* p = line.data();
  const char* const end = p + line.size();
  while (true) {
    while (p < end && space(*p)) ++p;
    if (p == end) return true;
    const char* token_end = p;
    while (token_end < end && !space(*token_end)) ++token_end;
    const char* first = p;
    if (*first == '+') {  // strtod's leading '+', which from_chars does not take
      ++first;
      if (first < token_end && *first == '-') return false;
    }
    double v = 0.0;
    const auto [stop, ec] = std::from_chars(first, token_end, v);
    if (stop != token_end || (ec != std::errc() && ec != std::errc::result_out_of_range)) return false;
    // Out of double's range: +-Inf or 0 as strtod gives (the callers reject the Inf).
    if (ec == std::errc::result_out_of_range) v = std::strtod(std::string(first, token_end).c_str(), nullptr);
    out.push_back(v);
    p = token_end;
  }
}

std::string where(const std::string& path, std::size_t line_number) {
  return path + ":" + std::to_string(line_number);
}

}  // namespace pcl_pwclo
