// Where the shipped default model is found.
#pragma once

#include <string>
#include <vector>

namespace pcl_pwclo {

/// File name of the shipped default model (models/ in the source tree, share/pcl_pwclo/models
/// when installed).
inline constexpr const char* kDefaultModelFile = "pwclo_default.pwclo";

/// The places searched, in order: $PWCLO_MODEL (a file), the source tree's models/, the install
/// prefix's share/pcl_pwclo/models/.
std::vector<std::string> defaultModelCandidates();

/// The first existing candidate; throws pcl_pwclo::Error listing every place searched when none exists.
std::string defaultModelPath();

}  // namespace pcl_pwclo
