// The augmentation flags shared by pwclo_train and pwclo_swa (whose BatchNorm statistics should
// see the training distribution): the order of the augmentation and whether it tilts PC1.
#pragma once

#include <CLI/CLI.hpp>

#include "pcl_pwclo/dataset/preprocess.h"

namespace pwclo_tools {

struct AugmentationFlags {
  bool before_crop = false;
  bool no_attitude = false;

  void add(CLI::App& app) {
    app.add_flag("--augment-before-crop", before_crop,
                 "not in the paper: move the raw scan 1 before the crop and the ground cut, so both clouds are "
                 "cut in their own frames as in a real motion (docs/network.md, \"Augmentation order\")");
    app.add_flag("--no-attitude-augmentation", no_attitude,
                 "not in the paper: no pitch or roll in the augmentation (yaw and translation kept); pitch and "
                 "roll are then learned from the data's own motion, e.g. pwclo_synth --vibration");
  }
  void apply(pwclo::AugmentationOptions& a) const {
    a.before_crop = before_crop;
    if (no_attitude) a.pitch_sigma = a.roll_sigma = 0.0;
  }
};

}  // namespace pwclo_tools
