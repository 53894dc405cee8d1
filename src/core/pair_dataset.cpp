#include "pcl_pwclo/core/pair_dataset.h"

#include "pcl_pwclo/core/error.h"
#include "pcl_pwclo/core/synth/labels.h"

namespace pwclo {

PairDataset::PairDataset(const std::string& root, const std::vector<std::string>& sequences,
                         PreprocessOptions preprocess, AugmentationOptions augmentation)
    : root_(root), names_(sequences), preprocess_(preprocess), augmentation_(augmentation) {
  if (sequences.empty()) throw Error(root + ": the split has no sequence; give at least one");
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    auto seq = std::make_unique<KittiSequence>(root, sequences[s]);
    if (!seq->hasGroundTruth()) {
      throw Error(root + "/poses/" + sequences[s] + ".txt: sequence " + sequences[s] +
                  " has no ground truth, so it cannot be used for training or validation; "
                  "remove it from the split");
    }
    for (std::size_t j = 0; j < seq->size(); ++j) {
      index_.emplace_back(static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(j));
    }
    sequences_.push_back(std::move(seq));
  }
}

std::pair<std::size_t, std::size_t> PairDataset::locate(std::size_t index) const {
  if (index >= index_.size()) {
    throw Error("pair " + std::to_string(index) + " out of range (" + std::to_string(index_.size()) + " pairs)");
  }
  return {index_[index].first, index_[index].second};
}

PairSample PairDataset::get(std::size_t index, Rng& rng, bool augment) const {
  const auto [s, j] = locate(index);
  const KittiSequence& seq = *sequences_[s];
  const std::size_t prev = j == 0 ? 0 : j - 1;
  PairSample out;
  out.sequence = names_[s];
  out.frame = j;
  const Scan scan1 = seq.scan(j);
  PreprocessResult pre1 = preprocess(scan1, preprocess_, rng, seq.scanPath(j));
  out.pc1 = std::move(pre1.points);
  if (motion_labels_) {
    std::vector<std::uint32_t> labels;
    try {
      labels = synth::readLabels(synth::labelPath(root_, names_[s], j), std::size_t(scan1.rows()));
    } catch (const Error& e) {
      throw Error(std::string(e.what()) + " (the mask supervision, --mask-supervision, needs pwclo_synth's "
                  "per-point labels of every training scan: train without it or write the sequence with pwclo_synth)");
    }
    out.moving1.resize(pre1.indices.size());
    for (std::size_t i = 0; i < pre1.indices.size(); ++i)
      out.moving1[i] = synth::isMovingLabel(labels[pre1.indices[i]]) ? 1.0f : 0.0f;
  }
  out.pc2 = preprocess(seq.scan(prev), preprocess_, rng, seq.scanPath(prev)).points;
  out.T_gt = seq.relativeLidar(j);
  if (augment) out.T_gt = augmentPair(out.pc1, out.T_gt, sampleAugmentation(augmentation_, rng));
  out.T_gt = orthonormalize(out.T_gt);
  out.q_gt = rotationToQuat(out.T_gt.topLeftCorner<3, 3>());
  out.t_gt = out.T_gt.topRightCorner<3, 1>();
  return out;
}

}  // namespace pwclo
