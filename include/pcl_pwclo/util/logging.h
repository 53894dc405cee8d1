// Warnings: printed to stderr by default; a program or a test may install its own sink.
#pragma once

#include <functional>
#include <string>

namespace pcl_pwclo {

using WarningSink = std::function<void(const std::string&)>;

/// Reports a warning through the installed sink (default: "pcl_pwclo: warning: ..." on stderr).
void warn(const std::string& message);

/// Replaces the warning sink; returns the previous one. Pass nullptr to restore stderr.
WarningSink setWarningSink(WarningSink sink);

}  // namespace pcl_pwclo
