// Small file helpers shared by every reader and writer: whole-file reads with clear errors, and
// atomic writes (a temporary file in the same folder, renamed over the target when complete), so
// that a failure never leaves a half-written result.
#pragma once

#include <cstddef>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace pcl_pwclo {

/// The most readFileBytes takes from a file that is not a regular file (a pipe, a device).
constexpr std::size_t kMaxStreamBytes = std::size_t{256} << 20;

/// The whole file as bytes; throws pcl_pwclo::Error naming the path when it cannot be read. Memory:
/// the file's size (one allocation) for a regular file; at most kMaxStreamBytes from a pipe or
/// device (an endless one such as /dev/zero gets an error, not all the memory).
std::string readFileBytes(const std::string& path);

/// Writes through `write` into `path` atomically: the data goes to `path.tmp.<pid>.<n>` first, which
/// is renamed to `path` only when `write` returned and the stream is good. Creates missing parent
/// folders. Throws pcl_pwclo::Error naming the path (and removes the temporary) on any failure.
void writeFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write, bool binary = false);

/// Parses the whitespace-separated numbers of one text line. Returns false on a token that is not
/// a number (strtod rules, whole token); "nan" and "inf" parse (callers decide about them).
bool parseNumbers(const std::string& line, std::vector<double>& out);

/// "path:line" for error messages.
std::string where(const std::string& path, std::size_t line_number);

}  // namespace pcl_pwclo
