// PWCLO-Net weight files (layout: weights_format.h): magic "PWCLONET", format version, the
// ModelConfig (text), then every named parameter and buffer (BatchNorm running statistics
// included), and an end marker.
// Loading checks magic, version, end marker (truncation), the config and every name and shape, and
// throws pcl_pwclo::Error naming the path and what is wrong.
#pragma once

#include <torch/torch.h>

#include <string>

#include "nn/pwclo_net.h"
#include "pcl_pwclo/nn/config.h"
#include "pcl_pwclo/nn/weights_format.h"

namespace pcl_pwclo::nn {

/// Writes `net` (its config, parameters and buffers) to `path` atomically.
void saveWeights(const PwcloNet& net, const std::string& path);
/// The config stored in a weight file (validates the header only).
ModelConfig readWeightsConfig(const std::string& path);
/// Builds the network of the stored config and loads its tensors (on the CPU).
PwcloNet loadWeights(const std::string& path);
/// Loads into an existing network; the file's config must equal net->config.
void loadWeightsInto(PwcloNet& net, const std::string& path);
/// Copies every parameter and buffer of `from` into `to` (onto `to`'s device); the two must have
/// the same tensors by name and shape (throws pcl_pwclo::Error naming the first that differs).
void copyWeights(const PwcloNet& from, PwcloNet& to);
/// A network of `from`'s config at another N (ModelConfig::withNumPoints) holding a copy of its
/// parameters and buffers: the same weights run or fine-tune at `num_points` (in `from`'s mode,
/// train or eval, on the CPU).
PwcloNet withNumPoints(const PwcloNet& from, int num_points);

}  // namespace pcl_pwclo::nn
