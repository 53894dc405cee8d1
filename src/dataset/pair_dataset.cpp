#include "pcl_pwclo/dataset/pair_dataset.h"

#include <filesystem>
#include <fstream>
#include <optional>
#include <utility>

#include "pcl_pwclo/dataset/labels.h"
#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo {
namespace {
constexpr double kKittiSensorHeightM = 1.73;               // the mount the default ground cut (-1.18 m) is for
constexpr double kMountYawRange = 3.14159265358979323846;  // the mount yaw is drawn in [-pi, pi)

// `sensor_height_m` of pwclo_synth's synth.txt (include/pcl_pwclo/synth/sequence_writer.h), if
// the sequence has that file; a value that is not a height is an error naming the file.
std::optional<double> synthSensorHeight(const std::string& root, const std::string& sequence) {
  const std::filesystem::path path = std::filesystem::path(root) / "sequences" / sequence / "synth.txt";
  std::ifstream in(path);
  if (!in) return std::nullopt;
  const std::string key = "sensor_height_m = ";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key, 0) != 0) continue;
    const std::string text = line.substr(key.size());
    char* end = nullptr;
    const double h = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !(h > 0.0 && h <= 10.0))
      throw Error(path.string() + ": sensor_height_m '" + text +
                  "' is not a mount height in metres (0 < H <= 10); rewrite the sequence with pwclo_synth");
    return h;
  }
  return std::nullopt;
}
}  // namespace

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
    PreprocessOptions pre = preprocess;
    if (const auto h = synthSensorHeight(root, sequences[s])) pre.ground_z_m += kKittiSensorHeightM - *h;
    preprocess_of_.push_back(pre);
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
  // --max-frame-gap G: the target is scan j - g with g uniform in 1..G (AugmentationOptions::
  // max_frame_gap), the motion of keyframes and low frame rates; clamped at frame 0.
  const std::size_t gap = augment && augmentation_.max_frame_gap > 1
                              ? 1 + std::size_t(rng.below(std::uint64_t(augmentation_.max_frame_gap)))
                              : 1;
  const std::size_t prev = j >= gap ? j - gap : 0;
  PairSample out;
  out.sequence = names_[s];
  out.frame = j;
  // --mount-yaw-augmentation: the pair as a sensor turned on its mount by a uniform yaw sees it
  // (AugmentationOptions::mount_yaw): both raw scans turned about z before anything else, the
  // ground truth conjugated (M T M^-1 carries M PC1 onto M PC2).
  const bool turn = augment && augmentation_.mount_yaw;
  const SE3 mount =
      turn ? makeSE3(quatFromAxisAngle(Vec3::UnitZ(), rng.uniform(-kMountYawRange, kMountYawRange)), Vec3::Zero())
           : SE3::Identity();
  Scan scan1 = seq.scan(j);
  if (turn) transformScan(scan1, mount);
  // --augment-before-crop: T_aug moves the raw scan, then both clouds are cropped and cut in
  // their own frames, as in a real motion (AugmentationOptions::before_crop).
  const bool early = augment && augmentation_.before_crop;
  SE3 T_aug = SE3::Identity();
  if (early) {
    T_aug = sampleAugmentation(augmentation_, rng);
    transformScan(scan1, T_aug);
  }
  PreprocessResult pre1 = preprocess(scan1, preprocess_of_[s], rng, seq.scanPath(j));
  out.pc1 = std::move(pre1.points);
  if (motion_labels_) {
    std::vector<std::uint32_t> labels;
    try {
      labels = readLabels(labelPath(root_, names_[s], j), std::size_t(scan1.rows()));
    } catch (const Error& e) {
      throw Error(std::string(e.what()) +
                  " (the mask supervision, --mask-supervision, needs pwclo_synth's "
                  "per-point labels of every training scan: train without it or write the sequence with pwclo_synth)");
    }
    out.moving1.resize(pre1.indices.size());
    for (std::size_t i = 0; i < pre1.indices.size(); ++i)
      out.moving1[i] = isMovingLabel(labels[pre1.indices[i]]) ? 1.0f : 0.0f;
  }
  Scan scan2 = seq.scan(prev);
  if (turn) transformScan(scan2, mount);
  out.pc2 = preprocess(scan2, preprocess_of_[s], rng, seq.scanPath(prev)).points;
  const SE3 T_rel =
      prev == j ? SE3::Identity() : relative(seq.poseLidar(prev), seq.poseLidar(j));  // frame 0: the identity pair
  out.T_gt = turn ? SE3(mount * T_rel * inverse(mount)) : T_rel;
  if (early) {
    out.T_gt = out.T_gt * inverse(T_aug);
  } else if (augment) {
    out.T_gt = augmentPair(out.pc1, out.T_gt, sampleAugmentation(augmentation_, rng));
  }
  // --mirror-augmentation: the whole pair and its ground truth mirrored left-right
  // (AugmentationOptions::mirror); mirrorY(T) = M T M is a rigid motion again.
  if (augment && augmentation_.mirror && rng.uniform() < 0.5) {
    out.pc1 = mirroredY(std::move(out.pc1));
    out.pc2 = mirroredY(std::move(out.pc2));
    out.T_gt = mirrorY(out.T_gt);
  }
  out.T_gt = orthonormalize(out.T_gt);
  out.q_gt = rotationToQuat(out.T_gt.topLeftCorner<3, 3>());
  out.t_gt = out.T_gt.topRightCorner<3, 1>();
  return out;
}

}  // namespace pcl_pwclo
