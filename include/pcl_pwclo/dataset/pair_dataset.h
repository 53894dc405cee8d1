// Training and validation pairs from sequences in KITTI layout (paper, "Implementation";
// docs/spec/network-spec.md §3.1-§3.4): pairs (j-1, j) with the network's PC1 = scan j (source) and
// PC2 = scan j-1 (target), T_gt = P_{j-1}^-1 P_j in the sensor frame; frame 0 gives the pair
// (0, 0) with the identity, as the authors' loader does.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/dataset/preprocess.h"

namespace pcl_pwclo {

/// One preprocessed pair.
struct PairSample {
  Points pc1;             ///< source: scan j, preprocessed (N x 3), augmented in training
  Points pc2;             ///< target: scan j-1, preprocessed (N x 3)
  SE3 T_gt;               ///< maps pc1 into pc2's frame (after augmentation: T * T_aug^-1)
  Quat q_gt;              ///< rotation of T_gt, [w, x, y, z] with w >= 0
  Vec3 t_gt;              ///< translation of T_gt, metres
  std::string sequence;   ///< sequence name
  std::size_t frame = 0;  ///< j
  /// 1 where pc1's point lies on a moving object, else 0 (pwclo_synth's labels); empty unless the
  /// dataset loads motion labels.
  std::vector<float> moving1;
};

class PairDataset {
 public:
  /// Opens every sequence of `root`. Each must have ground truth (ROOT/poses/NN.txt): a sequence
  /// without it is an error that names it. An empty list is an error.
  PairDataset(const std::string& root, const std::vector<std::string>& sequences, PreprocessOptions preprocess = {},
              AugmentationOptions augmentation = {});

  /// Number of pairs: the frame count of every sequence (frame 0 is the identity pair).
  std::size_t size() const { return index_.size(); }
  const std::vector<std::string>& sequences() const { return names_; }
  const KittiSequence& sequence(std::size_t s) const { return *sequences_[s]; }

  /// Also read pwclo_synth's per-point labels (ROOT/sequences/NN/labels) of every source scan
  /// into PairSample::moving1, for the mask supervision (src/nn/mask_supervision.h).
  /// get() then throws pcl_pwclo::Error naming the label file when it is missing or does not match.
  void loadMotionLabels(bool on) { motion_labels_ = on; }
  bool motionLabels() const { return motion_labels_; }

  /// The preprocessing of sequence `s`. The ground removal follows the sensor's mount: when the
  /// sequence has pwclo_synth's ROOT/sequences/NN/synth.txt with `sensor_height_m = H`, the cut
  /// is the given one shifted by (1.73 - H), i.e. the same clearance above the road as the given
  /// cut has for KITTI's HDL-64E at 1.73 m (the default -1.18 m becomes 0.55 - H, as
  /// pcl_pwclo::groundCutForSensorHeight gives). Other sequences keep the given options.
  const PreprocessOptions& preprocessOf(std::size_t s) const { return preprocess_of_[s]; }

  /// Pair `index` (0 <= index < size()), sampled with `rng`; augmented when `augment`.
  PairSample get(std::size_t index, Rng& rng, bool augment) const;
  /// (sequence number, frame j) of a pair index.
  std::pair<std::size_t, std::size_t> locate(std::size_t index) const;

 private:
  std::string root_;
  std::vector<std::string> names_;
  std::vector<std::unique_ptr<KittiSequence>> sequences_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> index_;
  PreprocessOptions preprocess_;
  std::vector<PreprocessOptions> preprocess_of_;  ///< per sequence: preprocess_ with its mount's ground cut
  AugmentationOptions augmentation_;
  bool motion_labels_ = false;
};

}  // namespace pcl_pwclo
