// pwclo_mask_stats: the embedding mask at work (paper Sec. 3.4, Fig. 7) measured with pwclo_synth's
// labels: the mean mask weight of the sampled points on moving objects against that of static
// points, over the pairs of labelled sequences.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <thread>
#include <unordered_map>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/dataset/labels.h"
#include "pcl_pwclo/metrics/input.h"
#include "pcl_pwclo/registration_core.h"
#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/file_io.h"
#include "pcl_pwclo/util/progress.h"
#include "tools/tool_main.h"

namespace {

/// Sums of the normalised mask weight (w x number of mask points: 1 = uniform) of one class.
struct ClassSum {
  double weight = 0.0;
  std::size_t points = 0;
  double mean() const { return points ? weight / double(points) : std::nan(""); }
};

struct SequenceStats {
  std::string sequence;
  std::size_t pairs = 0, unmatched = 0;
  ClassSum moving, fixed, ground;  // fixed: static scenery (label 0); ground: what the ground removal kept
  void add(const SequenceStats& o) {
    pairs += o.pairs;
    unmatched += o.unmatched;
    for (auto [a, b] : {std::pair{&moving, &o.moving}, {&fixed, &o.fixed}, {&ground, &o.ground}}) {
      a->weight += b->weight;
      a->points += b->points;
    }
  }
};

/// The sampled points are rows of the scan (cropping and sampling keep coordinates), so the exact
/// float bits of x, y, z find a point's label.
struct PointKey {
  std::uint32_t x, y, z;
  bool operator==(const PointKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PointKeyHash {
  std::size_t operator()(const PointKey& k) const {
    return (std::size_t(k.x) * 73856093u) ^ (std::size_t(k.y) * 19349663u) ^ (std::size_t(k.z) * 83492791u);
  }
};
PointKey keyOf(float x, float y, float z) {
  PointKey k{};
  std::memcpy(&k.x, &x, 4);
  std::memcpy(&k.y, &y, 4);
  std::memcpy(&k.z, &z, 4);
  return k;
}

SequenceStats measureSequence(const std::string& root, const std::string& sequence, std::size_t frames,
                              const pcl_pwclo::RegistrationOptions& options, bool progress) {
  const pcl_pwclo::KittiSequence seq(root, sequence);
  const std::size_t n = frames ? std::min(frames, seq.size()) : seq.size();
  if (n < 2)
    throw pcl_pwclo::Error("sequence " + sequence + " of " + root + ": needs at least 2 frames, has " +
                           std::to_string(n));
  pcl_pwclo::RegistrationCore core;
  core.options() = options;
  SequenceStats stats;
  stats.sequence = sequence;
  pcl_pwclo::Progress bar("mask " + sequence, n - 1, "pairs", progress);
  for (std::size_t j = 0; j < n; ++j) {
    const pcl_pwclo::Scan scan = seq.scan(j);
    const auto labels = pcl_pwclo::readLabels(pcl_pwclo::labelPath(root, sequence, j), std::size_t(scan.rows()));
    if (j == 0) {
      core.setTarget(scan);
      continue;
    }
    core.setSource(scan);
    const auto result = core.align(pcl_pwclo::SE3::Identity(), 1);
    std::unordered_map<PointKey, std::uint32_t, PointKeyHash> label_of;
    label_of.reserve(std::size_t(scan.rows()));
    for (Eigen::Index i = 0; i < scan.rows(); ++i)
      label_of[keyOf(scan(i, 0), scan(i, 1), scan(i, 2))] = labels[std::size_t(i)];
    const auto& pts = result.estimate.mask_points;
    const auto& w = result.estimate.mask_weights;
    const double scale = double(pts.rows());  // uniform weight -> 1
    for (Eigen::Index i = 0; i < pts.rows(); ++i) {
      const auto it = label_of.find(keyOf(pts(i, 0), pts(i, 1), pts(i, 2)));
      if (it == label_of.end()) {
        ++stats.unmatched;
        continue;
      }
      ClassSum& cls = pcl_pwclo::isMovingLabel(it->second)    ? stats.moving
                      : it->second == pcl_pwclo::kLabelGround ? stats.ground
                                                              : stats.fixed;
      cls.weight += double(w[i]) * scale;
      ++cls.points;
    }
    ++stats.pairs;
    core.swap();  // scan j becomes the next pair's target (encoded once)
    bar.advance();
  }
  bar.finish();
  return stats;
}

std::string row(const SequenceStats& s) {
  char line[256];
  std::snprintf(line, sizeof line, "%-8s %6zu %10zu %10zu %10zu %12.3f %12.3f %12.3f %8.3f %9zu", s.sequence.c_str(),
                s.pairs, s.moving.points, s.fixed.points, s.ground.points, s.moving.mean(), s.fixed.mean(),
                s.ground.mean(), s.moving.mean() / s.fixed.mean(), s.unmatched);
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "pwclo_mask_stats - the embedding mask at work, measured with pwclo_synth's labels.\n\n"
      "For every pair (j-1, j) of the sequences (source scan j, target scan j-1, identity guess), runs\n"
      "PWCLO-Net and reads the embedding mask of the output level (Eqs. 6-11: one weight per sampled\n"
      "source point, softmax over points). Each weight is normalised by the number of mask points\n"
      "(1 = uniform) and its point's label is read from ROOT/sequences/NN/labels/NNNNNN.label\n"
      "(pwclo_synth: 0 static, 1 ground, 100+k moving object k). Prints per sequence and over all:\n"
      "the sampled points on moving objects, static scenery and the ground the ground removal kept,\n"
      "their mean normalised weight and the ratio moving / static (below 1: the mask trusts moving objects less, as "
      "the paper's Fig. 7).\n\n"
      "Example:\n"
      "  pwclo_mask_stats --dataset data/synth --sequences 07-10 --frames 120 --out mask.csv\n"};
  std::string dataset, sequences = "07-10", out_csv;
  std::size_t frames = 0;
  bool quiet = false;
  pcl_pwclo::RegistrationOptions net;
  app.add_option("--dataset", dataset, "dataset root written by pwclo_synth (with labels/)")->required();
  app.add_option("--sequences", sequences, "sequences, e.g. 07-10 or 07,09")->capture_default_str();
  app.add_option("--frames", frames, "frames per sequence (0: all)")->capture_default_str();
  app.add_option("--model", net.model_path, "model file (default: the shipped model)");
  app.add_option("--device", net.device, "cpu | cuda | cuda:N")->capture_default_str();
  app.add_option("--threads", net.threads, "libtorch threads (0: all cores)")->capture_default_str();
  app.add_option("--seed", net.seed, "point-sampling seed")->capture_default_str();
  app.add_flag("--level-ground-cut", net.preprocess.level_ground_cut,
               "cut the ground parallel to the road plane fitted to each scan (for a model trained with "
               "pwclo_train --level-ground-cut; docs/network.md, \"Level ground cut\")");
  app.add_option("--out", out_csv, "also write the table as CSV to this file");
  app.add_flag("--quiet", quiet, "no progress lines");
  CLI11_PARSE(app, argc, argv);
  return pcl_pwclo::tools::runTool("pwclo_mask_stats", [&]() -> int {
    if (net.threads == 0) net.threads = static_cast<int>(std::thread::hardware_concurrency());
    net.preprocess.num_points = 0;  // the model's N
    std::vector<SequenceStats> all;
    SequenceStats total;
    total.sequence = "all";
    for (const auto& s : pcl_pwclo::parseSequenceList(sequences)) {
      all.push_back(measureSequence(dataset, s, frames, net, !quiet));
      total.add(all.back());
    }
    all.push_back(total);
    std::printf("%-8s %6s %10s %10s %10s %12s %12s %12s %8s %9s\n", "sequence", "pairs", "moving_pts", "static_pts",
                "ground_pts", "moving_w_xN", "static_w_xN", "ground_w_xN", "ratio", "unmatched");
    for (const auto& s : all) std::printf("%s\n", row(s).c_str());
    if (!out_csv.empty()) {
      pcl_pwclo::writeFileAtomic(out_csv, [&](std::ostream& o) {
        o << "sequence,pairs,moving_points,static_points,ground_points,moving_mean_weight_xN,static_mean_weight_xN,"
             "ground_mean_weight_xN,ratio,unmatched\n";
        for (const auto& s : all)
          o << s.sequence << ',' << s.pairs << ',' << s.moving.points << ',' << s.fixed.points << ',' << s.ground.points
            << ',' << s.moving.mean() << ',' << s.fixed.mean() << ',' << s.ground.mean() << ','
            << s.moving.mean() / s.fixed.mean() << ',' << s.unmatched << '\n';
      });
    }
    return 0;
  });
}
