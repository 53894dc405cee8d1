// The training-distribution flags shared by pwclo_train and pwclo_swa (whose BatchNorm statistics
// should see the training distribution): the order of the augmentation, whether it tilts PC1,
// whether it mirrors half the pairs, whether it turns every pair about z, how far apart a pair's
// scans are, and the ground cut's plane.
#pragma once

#include <CLI/CLI.hpp>

#include "pcl_pwclo/dataset/preprocess.h"
#include "pcl_pwclo/nn/config.h"

namespace pcl_pwclo::tools {

struct AugmentationFlags {
  bool before_crop = false;
  bool no_attitude = false;
  bool level_ground_cut = false;
  bool mirror = false;
  bool mount_yaw = false;
  int max_frame_gap = 1;

  void add(CLI::App& app) {
    app.add_flag("--augment-before-crop", before_crop,
                 "not in the paper: move the raw scan 1 before the crop and the ground cut, so both clouds are "
                 "cut in their own frames as in a real motion (docs/network.md, \"Augmentation order\")");
    app.add_flag("--no-attitude-augmentation", no_attitude,
                 "not in the paper: no pitch or roll in the augmentation (yaw and translation kept); pitch and "
                 "roll are then learned from the data's own motion, e.g. pwclo_synth --vibration");
    app.add_flag("--level-ground-cut", level_ground_cut,
                 "not in the paper: cut the ground parallel to the road plane fitted to each scan, not level in the "
                 "sensor frame; a model trained with it is run with it (pwclo_odometry --level-ground-cut; "
                 "docs/network.md, \"Level ground cut\")");
    app.add_flag("--mirror-augmentation", mirror,
                 "not in the paper: mirror half of the training pairs left-right, both clouds and the ground "
                 "truth (the yaw and the lateral motion change sign), so that left and right turns are equally "
                 "common (docs/network.md, \"Mirrored training pairs\")");
    app.add_flag("--mount-yaw-augmentation", mount_yaw,
                 "not in the paper: turn both clouds of every training pair about z by a uniform yaw before the "
                 "crop, the ground truth with them, as a sensor mounted backwards or sideways sees the drive "
                 "(docs/network.md, \"Mount yaw augmentation\")");
    app.add_option("--max-frame-gap", max_frame_gap,
                   "not in the paper: pair scan j with scan j - g, g uniform in 1..N, for the larger motions of "
                   "keyframes and low frame rates (docs/network.md, \"Frame gaps\"); 1: consecutive scans")
        ->capture_default_str()
        ->check(CLI::Range(1, 50));
  }
  void apply(pcl_pwclo::AugmentationOptions& a) const {
    a.before_crop = before_crop;
    a.mirror = mirror;
    a.mount_yaw = mount_yaw;
    a.max_frame_gap = max_frame_gap;
    if (no_attitude) a.pitch_sigma = a.roll_sigma = 0.0;
  }
  void apply(pcl_pwclo::PreprocessOptions& p) const { p.level_ground_cut = level_ground_cut; }
  /// pwclo_train: the model records the cut it is trained with (nn::ModelConfig::level_ground_cut).
  void apply(pcl_pwclo::nn::ModelConfig& c) const { c.level_ground_cut = level_ground_cut; }
};

}  // namespace pcl_pwclo::tools
