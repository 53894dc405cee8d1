// The configuration of PWCLO-Net (Wang et al., CVPR 2021): points per level, neighbour counts,
// MLP widths, the mode (paper / paper-no-centre / release, see docs/spec/network-spec.md, preface)
// and the ablation switches of the paper's Table 3. Plain types only (no torch), so the non-torch
// inference API (nn/pose_estimator.h) and the tools can use it.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace pcl_pwclo::nn {

/// Which form of the network (docs/spec/network-spec.md, preface).
enum class Mode {
  Paper,          ///< Eq. 1 literally: set-conv input [x_k - x_i, f_k, f_i^c]; live initial cost volume.
  PaperNoCentre,  ///< As Paper without the centre feature f_i^c (PointNet++ / HALFlow style).
  Release,        ///< The authors' released code: 6-channel set-conv inputs, dead initial cost volume.
};

/// How the refined translation is composed (docs/spec/network-spec.md §1.5 step 7).
enum class TranslationComposition {
  ModeDefault,  ///< Residual for the paper modes, Coarse for release.
  Residual,     ///< t = R(dq) t_coarse + dt (Eq. 13, the consistent composition; "fixed").
  Coarse,       ///< t = R(q_coarse) t_coarse + dt (the released code).
};

std::string modeName(Mode mode);
/// Parses "paper", "paper-no-centre" or "release"; throws pcl_pwclo::Error otherwise.
Mode parseMode(const std::string& name);

struct ModelConfig;
/// Switches one of the paper's Table 3 ablations on by name: no-mask, independent-masks,
/// no-pose-warping, no-warp-refinement, first-embedding-last-level (underscores work too);
/// throws pcl_pwclo::Error listing the names for any other.
void applyAblation(ModelConfig& config, const std::string& name);
std::string compositionName(TranslationComposition c);
TranslationComposition parseComposition(const std::string& name);

/// One level of the siamese feature pyramid (Sec. 3.2, Eq. 1; docs/spec/network-spec.md §1.2).
struct PyramidLevel {
  int npoint;            ///< points after farthest point sampling
  int k;                 ///< kNN group size
  std::vector<int> mlp;  ///< shared MLP widths
};

/// Bounds that validate() enforces (the paper's network is far inside them: N = 8192, widths
/// <= 256, k <= 32): a weight file's config outside them is corrupt, and rejecting it bounds the
/// memory a model can ask for before a single tensor is read.
constexpr int kMaxNumPoints = 1 << 17;  ///< 131072 points per scan
constexpr int kMaxWidth = 1024;         ///< MLP widths (pose_hidden: 4x)
constexpr int kMaxMlpLayers = 8;        ///< layers per MLP width list
constexpr int kMaxNeighbours = 256;     ///< every k (kNN group, cost-volume and up-conv neighbours)

/// Everything that fixes the network's shape and behaviour; the defaults are the paper's.
/// A reduced model for tests is one change: e.g. `num_points = 512` and `levels[i].npoint` smaller.
struct ModelConfig {
  Mode mode = Mode::Paper;
  int num_points = 8192;  ///< N, points of each input scan
  /// l0..l3 = 2048 / 1024 / 256 / 64 points (docs/spec/network-spec.md §1.2).
  std::array<PyramidLevel, 4> levels{
      {{2048, 32, {8, 8, 16}}, {1024, 32, {16, 16, 32}}, {256, 16, {32, 32, 64}}, {64, 16, {64, 64, 128}}}};
  int embedding_k = 16;  ///< K of the set conv l2 -> l3 for E^3 (layer3_flow)
  std::vector<int> embedding_mlp{128, 64, 64};
  int initial_kq = 32;                      ///< initial cost volume: neighbours in PC2 (Sec. 3.3)
  int refine_kq = 6;                        ///< refinement cost volumes: neighbours in PC2
  int cost_k = 4;                           ///< cost volume: neighbours within PC1 (patch-to-patch)
  std::vector<int> cost_mlp1{128, 64, 64};  ///< matching feature MLP (Eq. 2)
  std::vector<int> cost_mlp2{128, 64};      ///< attention MLPs (Eqs. 3, 5); last width = embedding width
  std::vector<int> predict_mlp{128, 64};    ///< embedding / mask MLPs (Eqs. 6, 10, 11)
  int upconv_k = 8;                         ///< set up-conv neighbours
  std::vector<int> upconv_mlp1{128, 64};
  std::vector<int> upconv_mlp2{64};
  int pose_hidden = 256;  ///< FC before the q / t heads (Eqs. 7-8)
  double dropout = 0.5;   ///< in the pose heads, train mode only
  double bn_eps = 1e-3;
  double bn_momentum = 0.5;  ///< torch momentum = 1 - TF decay; scheduled in training

  TranslationComposition composition = TranslationComposition::ModeDefault;
  // Table 3 ablations (all false = the full network).
  bool ablate_no_mask = false;                     ///< pose from a plain mean of the embedding
  bool ablate_independent_masks = false;           ///< each level's mask from [E^l, F1^l] only
  bool ablate_no_pose_warping = false;             ///< refinement cost volumes on un-warped PC1
  bool ablate_no_warp_refinement = false;          ///< only the coarse l3 pose (one output level)
  bool ablate_first_embedding_last_level = false;  ///< initial cost volume at l3 (64 points)

  /// The preprocessing the weights expect, not the network: trained with the level ground cut
  /// (not in the paper; PreprocessOptions::level_ground_cut, docs/network.md, "Level ground cut").
  /// PWCLORegistration then always cuts that way. Stored in the config text only when set, so
  /// older files read as false; ignored where a checkpoint or --init model is matched to a run
  /// (networkKey).
  bool level_ground_cut = false;
  /// The level ground cut a run of this model uses: the one asked for, and always when the model
  /// was trained with it (level_ground_cut).
  bool levelGroundCutFor(bool requested) const { return requested || level_ground_cut; }

  /// True when the composition in effect is Residual.
  bool residualComposition() const;
  /// True when the release's 6-channel set-conv input [x_k - x_i, x_k] is used.
  bool releaseSetConv() const { return mode == Mode::Release; }
  /// The initial cost volume's output feeds E^3 (false in release mode: dead code there).
  bool initialCostVolumeLive() const { return mode != Mode::Release; }
  /// Mask refinement MLP at l0 (paper modes; the release has none).
  bool maskRefineAtOutput() const { return mode != Mode::Release || ablate_independent_masks; }
  /// Number of pose outputs (4, or 1 without warp-refinement).
  int numOutputLevels() const { return ablate_no_warp_refinement ? 1 : 4; }

  /// Throws pcl_pwclo::Error naming the field when the config is inconsistent.
  void validate() const;
  /// A canonical "key=value" text, one a line: stored in weight files and compared on load.
  std::string serialize() const;
  /// serialize() without the preprocessing keys (level_ground_cut): what a checkpoint or an --init
  /// model must share with the run that loads it.
  std::string networkKey() const;
  /// Inverse of serialize(); throws pcl_pwclo::Error naming `source` and the bad line.
  static ModelConfig deserialize(const std::string& text, const std::string& source);
  /// A config with `n` input points and every level scaled by n / 8192 (at least k points).
  static ModelConfig reduced(int n, Mode mode = Mode::Paper);
  /// This config with its point counts (num_points, every level's npoint and k, every
  /// neighbour count) those of reduced(n) (or the paper's at n = 8192), everything else kept:
  /// the weights' shapes depend on none of them, so a model trained at one N runs or fine-tunes
  /// at another. Throws pcl_pwclo::Error when this config's point counts are not the scaled ones of
  /// its own num_points (a hand-made config: change it by hand).
  ModelConfig withNumPoints(int n) const;
};

}  // namespace pcl_pwclo::nn
