#include "metrics/text_table.h"

#include <cmath>
#include <cstdio>

namespace pcl_pwclo::text_table {

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string full(double v, const char* none) {
  if (!std::isfinite(v)) return none;
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string pad(const std::string& s, std::size_t width, bool left) {
  if (s.size() >= width) return s;
  return left ? s + std::string(width - s.size(), ' ') : std::string(width - s.size(), ' ') + s;
}

std::string centre(const std::string& s, std::size_t width) {
  if (s.size() >= width) return s;
  const std::size_t l = (width - s.size()) / 2;
  return std::string(l, ' ') + s + std::string(width - s.size() - l, ' ');
}

}  // namespace pcl_pwclo::text_table
