// Errors of pcl_pwclo: one exception type whose message names the file, the value and the fix.
#pragma once

#include <stdexcept>
#include <string>

namespace pcl_pwclo {

/// Thrown for bad input (a missing or malformed file, a bad option value, too few points...).
/// The message always says what was wrong, where, and what to do about it.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace pcl_pwclo
