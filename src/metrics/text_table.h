// The cells of the metric report's text tables (pwclo_eval's table.txt and table.md, the CSV
// columns): numbers at a fixed number of decimals or at full precision, text padded or centred to
// a column width. Internal to the metric (src/metrics/report.cpp).
#pragma once

#include <cstddef>
#include <string>

namespace pcl_pwclo::text_table {

/// v with `decimals` digits after the point; "-" when v is not finite (no value).
std::string fixed(double v, int decimals);
/// v at full precision (%.10g) for machine-readable files; `none` when v is not finite.
std::string full(double v, const char* none);
/// s right-aligned (or left-aligned) in `width` columns; s itself when it is wider.
std::string pad(const std::string& s, std::size_t width, bool left = false);
/// s centred in `width` columns (the extra space on the right); s itself when it is wider.
std::string centre(const std::string& s, std::size_t width);

}  // namespace pcl_pwclo::text_table
