// ModelConfig: names, validation, and the text form stored in weight files
// (docs/spec/network-spec.md §1.2-1.5).
#include "pcl_pwclo/nn/config.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::nn {

std::string modeName(Mode mode) {
  switch (mode) {
    case Mode::Paper:
      return "paper";
    case Mode::PaperNoCentre:
      return "paper-no-centre";
    case Mode::Release:
      return "release";
  }
  return "?";
}

Mode parseMode(const std::string& name) {
  if (name == "paper") return Mode::Paper;
  if (name == "paper-no-centre") return Mode::PaperNoCentre;
  if (name == "release") return Mode::Release;
  throw Error("unknown model mode '" + name + "'; use paper, paper-no-centre or release");
}

void applyAblation(ModelConfig& c, const std::string& name) {
  std::string n = name;
  std::replace(n.begin(), n.end(), '_', '-');
  if (n == "no-mask")
    c.ablate_no_mask = true;
  else if (n == "independent-masks")
    c.ablate_independent_masks = true;
  else if (n == "no-pose-warping")
    c.ablate_no_pose_warping = true;
  else if (n == "no-warp-refinement")
    c.ablate_no_warp_refinement = true;
  else if (n == "first-embedding-last-level")
    c.ablate_first_embedding_last_level = true;
  else
    throw Error("unknown ablation '" + name +
                "' (the paper's Table 3); use no-mask, independent-masks, "
                "no-pose-warping, no-warp-refinement or first-embedding-last-level");
}

std::string compositionName(TranslationComposition c) {
  switch (c) {
    case TranslationComposition::ModeDefault:
      return "mode-default";
    case TranslationComposition::Residual:
      return "residual";
    case TranslationComposition::Coarse:
      return "coarse";
  }
  return "?";
}

TranslationComposition parseComposition(const std::string& name) {
  if (name == "mode-default") return TranslationComposition::ModeDefault;
  if (name == "residual" || name == "fixed") return TranslationComposition::Residual;
  if (name == "coarse" || name == "release") return TranslationComposition::Coarse;
  throw Error("unknown translation composition '" + name + "'; use mode-default, residual or coarse");
}

bool ModelConfig::residualComposition() const {
  if (composition == TranslationComposition::ModeDefault) return mode != Mode::Release;
  return composition == TranslationComposition::Residual;
}

namespace {
void check(bool ok, const std::string& what) {
  if (!ok) throw Error("invalid PWCLO-Net config: " + what);
}
std::string ints(const std::vector<int>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s;
}
std::vector<int> parseInts(const std::string& s) {
  std::vector<int> v;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ',')) v.push_back(std::stoi(tok));
  return v;
}
}  // namespace

void ModelConfig::validate() const {
  // Upper bounds too: the config comes from a weight file, and a corrupt or hostile one must get
  // an error, not a network of a billion-wide layers (docs/robustness.md, "Memory bounds").
  check(num_points >= 8 && num_points <= kMaxNumPoints,
        "num_points = " + std::to_string(num_points) + " (need 8 .. " + std::to_string(kMaxNumPoints) + ")");
  const auto widths = [](const std::vector<int>& mlp, const std::string& name) {
    check(mlp.size() <= static_cast<std::size_t>(kMaxMlpLayers),
          name + " has " + std::to_string(mlp.size()) + " layers (at most " + std::to_string(kMaxMlpLayers) + ")");
    for (int w : mlp)
      check(w >= 1 && w <= kMaxWidth,
            name + " has a width " + std::to_string(w) + " (need 1 .. " + std::to_string(kMaxWidth) + ")");
  };
  const auto neighbours = [](int k, const std::string& name) {
    check(k <= kMaxNeighbours, name + " = " + std::to_string(k) + " (at most " + std::to_string(kMaxNeighbours) + ")");
  };
  for (int i = 0; i < 4; ++i) {
    widths(levels[i].mlp, "levels[" + std::to_string(i) + "].mlp");
    neighbours(levels[i].k, "levels[" + std::to_string(i) + "].k");
  }
  widths(embedding_mlp, "embedding_mlp");
  widths(cost_mlp1, "cost_mlp1");
  widths(cost_mlp2, "cost_mlp2");
  widths(predict_mlp, "predict_mlp");
  widths(upconv_mlp1, "upconv_mlp1");
  widths(upconv_mlp2, "upconv_mlp2");
  neighbours(embedding_k, "embedding_k");
  neighbours(initial_kq, "initial_kq");
  neighbours(refine_kq, "refine_kq");
  neighbours(cost_k, "cost_k");
  neighbours(upconv_k, "upconv_k");
  check(pose_hidden >= 1 && pose_hidden <= 4 * kMaxWidth,
        "pose_hidden = " + std::to_string(pose_hidden) + " (need 1 .. " + std::to_string(4 * kMaxWidth) + ")");
  check(std::isfinite(bn_eps) && std::isfinite(bn_momentum), "bn_eps and bn_momentum must be finite");
  int prev = num_points;
  for (int i = 0; i < 4; ++i) {
    const auto& l = levels[i];
    const std::string n = "levels[" + std::to_string(i) + "]";
    check(l.npoint >= 1 && l.npoint <= prev,
          n + ".npoint = " + std::to_string(l.npoint) + " must be in [1, " + std::to_string(prev) + "]");
    check(l.k >= 1 && l.k <= prev,
          n + ".k = " + std::to_string(l.k) + " exceeds the " + std::to_string(prev) + " points it groups from");
    check(!l.mlp.empty(), n + ".mlp is empty");
    prev = l.npoint;
  }
  check(embedding_k >= 1 && embedding_k <= levels[2].npoint, "embedding_k exceeds levels[2].npoint");
  const int init_level_pts = ablate_first_embedding_last_level ? levels[3].npoint : levels[2].npoint;
  check(initial_kq >= 1 && initial_kq <= init_level_pts,
        "initial_kq = " + std::to_string(initial_kq) + " exceeds the PC2 points of its level");
  check(refine_kq >= 1 && refine_kq <= levels[2].npoint, "refine_kq exceeds levels[2].npoint");
  check(cost_k >= 1 && cost_k <= levels[3].npoint, "cost_k exceeds levels[3].npoint");
  check(upconv_k >= 1 && upconv_k <= levels[3].npoint, "upconv_k exceeds levels[3].npoint");
  check(!cost_mlp1.empty() && !cost_mlp2.empty() && !predict_mlp.empty() && !upconv_mlp1.empty() &&
            !upconv_mlp2.empty() && !embedding_mlp.empty(),
        "an MLP width list is empty");
  check(dropout >= 0.0 && dropout < 1.0, "dropout must be in [0, 1)");
  check(bn_eps > 0.0, "bn_eps must be positive");
}

std::string ModelConfig::serialize() const {
  std::ostringstream o;
  o << "mode=" << modeName(mode) << "\n";
  o << "num_points=" << num_points << "\n";
  for (int i = 0; i < 4; ++i) {
    o << "level" << i << ".npoint=" << levels[i].npoint << "\n";
    o << "level" << i << ".k=" << levels[i].k << "\n";
    o << "level" << i << ".mlp=" << ints(levels[i].mlp) << "\n";
  }
  o << "embedding_k=" << embedding_k << "\n";
  o << "embedding_mlp=" << ints(embedding_mlp) << "\n";
  o << "initial_kq=" << initial_kq << "\n";
  o << "refine_kq=" << refine_kq << "\n";
  o << "cost_k=" << cost_k << "\n";
  o << "cost_mlp1=" << ints(cost_mlp1) << "\n";
  o << "cost_mlp2=" << ints(cost_mlp2) << "\n";
  o << "predict_mlp=" << ints(predict_mlp) << "\n";
  o << "upconv_k=" << upconv_k << "\n";
  o << "upconv_mlp1=" << ints(upconv_mlp1) << "\n";
  o << "upconv_mlp2=" << ints(upconv_mlp2) << "\n";
  o << "pose_hidden=" << pose_hidden << "\n";
  o << "dropout=" << dropout << "\n";
  o << "bn_eps=" << bn_eps << "\n";
  o << "composition=" << compositionName(composition) << "\n";
  o << "ablate_no_mask=" << ablate_no_mask << "\n";
  o << "ablate_independent_masks=" << ablate_independent_masks << "\n";
  o << "ablate_no_pose_warping=" << ablate_no_pose_warping << "\n";
  o << "ablate_no_warp_refinement=" << ablate_no_warp_refinement << "\n";
  o << "ablate_first_embedding_last_level=" << ablate_first_embedding_last_level << "\n";
  if (level_ground_cut) o << "level_ground_cut=1\n";
  return o.str();
}

std::string ModelConfig::networkKey() const {
  ModelConfig c = *this;
  c.level_ground_cut = false;
  return c.serialize();
}

ModelConfig ModelConfig::deserialize(const std::string& text, const std::string& source) {
  ModelConfig c;
  std::map<std::string, std::string> kv;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    if (line.empty()) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) throw Error(source + ": bad config line '" + line + "' (expected key=value)");
    kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  auto get = [&](const std::string& key) -> const std::string& {
    auto it = kv.find(key);
    if (it == kv.end())
      throw Error(source + ": config has no '" + key + "'; the file is not a PWCLO-Net model of this version");
    return it->second;
  };
  try {
    c.mode = parseMode(get("mode"));
    c.num_points = std::stoi(get("num_points"));
    for (int i = 0; i < 4; ++i) {
      const std::string p = "level" + std::to_string(i);
      c.levels[i].npoint = std::stoi(get(p + ".npoint"));
      c.levels[i].k = std::stoi(get(p + ".k"));
      c.levels[i].mlp = parseInts(get(p + ".mlp"));
    }
    c.embedding_k = std::stoi(get("embedding_k"));
    c.embedding_mlp = parseInts(get("embedding_mlp"));
    c.initial_kq = std::stoi(get("initial_kq"));
    c.refine_kq = std::stoi(get("refine_kq"));
    c.cost_k = std::stoi(get("cost_k"));
    c.cost_mlp1 = parseInts(get("cost_mlp1"));
    c.cost_mlp2 = parseInts(get("cost_mlp2"));
    c.predict_mlp = parseInts(get("predict_mlp"));
    c.upconv_k = std::stoi(get("upconv_k"));
    c.upconv_mlp1 = parseInts(get("upconv_mlp1"));
    c.upconv_mlp2 = parseInts(get("upconv_mlp2"));
    c.pose_hidden = std::stoi(get("pose_hidden"));
    c.dropout = std::stod(get("dropout"));
    c.bn_eps = std::stod(get("bn_eps"));
    c.composition = parseComposition(get("composition"));
    c.ablate_no_mask = get("ablate_no_mask") == "1";
    c.ablate_independent_masks = get("ablate_independent_masks") == "1";
    c.ablate_no_pose_warping = get("ablate_no_pose_warping") == "1";
    c.ablate_no_warp_refinement = get("ablate_no_warp_refinement") == "1";
    c.ablate_first_embedding_last_level = get("ablate_first_embedding_last_level") == "1";
    const auto level = kv.find("level_ground_cut");  // optional: older files have none
    c.level_ground_cut = level != kv.end() && level->second == "1";
  } catch (const std::logic_error& e) {
    throw Error(source + ": malformed config value (" + e.what() + ")");
  }
  c.validate();
  return c;
}

ModelConfig ModelConfig::reduced(int n, Mode mode) {
  ModelConfig c;
  c.mode = mode;
  c.num_points = n;
  int prev = n;
  for (auto& l : c.levels) {
    l.npoint = std::min(prev, std::max(8, static_cast<int>(static_cast<long>(l.npoint) * n / 8192)));
    l.k = std::min(l.k, prev);
    prev = l.npoint;
  }
  c.embedding_k = std::min(c.embedding_k, c.levels[2].npoint);
  c.initial_kq = std::min(c.initial_kq, c.levels[3].npoint);
  c.refine_kq = std::min(c.refine_kq, c.levels[3].npoint);
  c.cost_k = std::min(c.cost_k, c.levels[3].npoint);
  c.upconv_k = std::min(c.upconv_k, c.levels[3].npoint);
  return c;
}

namespace {
// Copies the point counts of `from` into `to`.
void copyCounts(const ModelConfig& from, ModelConfig& to) {
  to.num_points = from.num_points;
  for (std::size_t i = 0; i < to.levels.size(); ++i) {
    to.levels[i].npoint = from.levels[i].npoint;
    to.levels[i].k = from.levels[i].k;
  }
  to.embedding_k = from.embedding_k;
  to.initial_kq = from.initial_kq;
  to.refine_kq = from.refine_kq;
  to.cost_k = from.cost_k;
  to.upconv_k = from.upconv_k;
}
}  // namespace

ModelConfig ModelConfig::withNumPoints(int n) const {
  if (n < 64 || n > kMaxNumPoints)
    throw Error("a model's N must be within 64.." + std::to_string(kMaxNumPoints) + " points, got " +
                std::to_string(n));
  // Only the standard scaling is re-scaled: the counts of this config must be those of its own N.
  ModelConfig own = *this;
  copyCounts(reduced(num_points, mode), own);  // reduced(8192) is the paper's config
  if (own.serialize() != serialize())
    throw Error("the model's point counts are not the standard scaling of its N = " + std::to_string(num_points) +
                " (ModelConfig::reduced); a hand-made configuration is re-scaled by hand");
  ModelConfig out = *this;
  copyCounts(reduced(n, mode), out);
  out.validate();
  return out;
}

}  // namespace pcl_pwclo::nn
