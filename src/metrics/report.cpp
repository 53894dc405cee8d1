#include "pcl_pwclo/metrics/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "metrics/text_table.h"
#include "pcl_pwclo/util/file_io.h"

namespace pcl_pwclo {

using text_table::centre;
using text_table::fixed;
using text_table::full;
using text_table::pad;

namespace {

constexpr const char* kUnits =
    "t_rel in % (mean translation error / segment length x 100), r_rel in deg/100 m (mean rotation "
    "error, rad/m x 180/pi x 100; the devkit's stats.txt uses rad/m, the leaderboard deg/m)";

std::string lengthsList(const MetricOptions& o, const char* sep) {
  std::ostringstream s;
  for (std::size_t i = 0; i < o.lengths_m.size(); ++i) s << (i ? sep : "") << full(o.lengths_m[i], "");
  return s.str();
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

namespace {

// The q-quantile (nearest rank) of the one-frame errors of a sequence, frame 0 excluded.
double pairQuantile(const SequenceEvaluation& s, double q, bool rotation) {
  std::vector<double> v;
  for (const FrameError& f : s.frame_errors)
    if (f.frame > 0) v.push_back(rotation ? f.relative_r_deg : f.relative_t_m);
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * double(v.size())));  // nearest rank, 1-based
  return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}

// The mean signed one-pair rotation error vector (NaN when the sequence has no pair).
Vec3 pairRotationBias(const SequenceEvaluation& s) {
  Vec3 sum = Vec3::Zero();
  std::size_t n = 0;
  for (const FrameError& f : s.frame_errors)
    if (f.frame > 0) {
      sum += f.relative_r_axis_deg;
      ++n;
    }
  return n == 0 ? Vec3::Constant(std::nan("")) : Vec3(sum / double(n));
}

// Drops the spaces that the cell padding leaves at the end of each line.
std::string trimLineEnds(const std::string& text) {
  std::istringstream in(text);
  std::string out, line;
  while (std::getline(in, line)) {
    line.erase(line.find_last_not_of(' ') + 1);
    out += line + "\n";
  }
  return out;
}

bool anyTiming(const Evaluation& ev) {
  for (const auto& m : ev.methods)
    if (m.timing) return true;
  return false;
}

std::string threadsText(int threads) {
  return threads < 0 ? "mixed" : threads == 0 ? "-" : std::to_string(threads);
}

std::string peakText(const MethodTiming& t) {
  return fixed(t.peak_rss_mib, 0);
}

constexpr const char* kTimingNote =
    "time per frame pair = pwclo_odometry's preprocessing + registration (scans pre-loaded, not "
    "timed), over every pair of the sequences; peak memory = the largest peak RSS of the runs";

constexpr std::size_t kCell = 17;  // "  t_rel   r_rel  "

// The width of the method-name column: the longest name, at least "Method".
std::size_t methodNameWidth(const Evaluation& ev) {
  std::size_t name_w = std::string("Method").size();
  for (const auto& m : ev.methods) name_w = std::max(name_w, m.name.size());
  return name_w;
}

// The title of the text table: the metric, its segments, precision and units.
void writeTableHeading(std::ostream& out, const Evaluation& ev) {
  out << "KITTI odometry metric (" << ev.options.describeLengths() << "; precision "
      << precisionName(ev.options.precision) << ")\n"
      << "Units: " << kUnits << ".\n"
      << "Mean of seqs = arithmetic mean of the per-sequence values (the paper's mean column); "
         "Pooled = mean over every record of every sequence (the devkit's stats.txt).\n\n";
}

// The head of a table: the method column and `groups`, each over `columns` (`width` wide), then
// a rule.
void writeTableHead(std::ostream& out, std::size_t name_w, const std::vector<std::string>& groups,
                    const std::string& columns, std::size_t width) {
  out << pad("Method", name_w + 1, true);
  for (const auto& g : groups) out << "|" << centre(g, width);
  out << "\n" << std::string(name_w + 1, ' ');
  for (std::size_t g = 0; g < groups.size(); ++g) out << "|" << centre(columns, width);
  out << "\n" << std::string(name_w + 1, '-');
  for (std::size_t g = 0; g < groups.size(); ++g) out << "+" << std::string(width, '-');
  out << "\n";
}

// One "t_rel r_rel" cell of the main table.
std::string meanCell(const ErrorMean& m) {
  return "|" + pad(fixed(m.t_rel_pct, 2), 7) + " " + pad(fixed(m.r_rel_deg_per_100m, 2), 7) + "  ";
}

// The main table: t_rel / r_rel per sequence, their mean and the pooled mean, one row per method.
void writeMeanTable(std::ostream& out, const Evaluation& ev, std::size_t name_w) {
  std::vector<std::string> groups = ev.sequences;
  groups.push_back("Mean of seqs");
  groups.push_back("Pooled");
  writeTableHead(out, name_w, groups, "t_rel   r_rel", kCell);
  for (const auto& m : ev.methods) {
    out << pad(m.name, name_w + 1, true);
    for (const auto& s : m.sequences) out << meanCell(s.mean);
    out << meanCell(m.mean_of_sequences) << meanCell(m.pooled) << "\n";
  }
}

// A per-sequence table: a title, the sequences over `columns`, then one row per method.
void writePerSequenceTable(std::ostream& out, const Evaluation& ev, std::size_t name_w, const std::string& title,
                           const std::string& columns, std::size_t width,
                           const std::function<std::string(const SequenceEvaluation&)>& cells) {
  out << "\n" << title << "\n\n";
  writeTableHead(out, name_w, ev.sequences, columns, width);
  for (const auto& m : ev.methods) {
    out << pad(m.name, name_w + 1, true);
    for (const auto& s : m.sequences) out << "|" << cells(s) << "  ";
    out << "\n";
  }
}

// The per-sequence tables: ATE and records, one-pair error quantiles, rotation bias and tracking.
void writeSequenceTables(std::ostream& out, const Evaluation& ev, std::size_t name_w) {
  writePerSequenceTable(
      out, ev, name_w,
      "ATE [m] (translation RMSE after a rigid Umeyama alignment, no scale) and the number of records per sequence",
      "ATE   records", kCell, [&](const SequenceEvaluation& s) {
        return pad(fixed(s.ate_m, 2), 7) + " " + pad(std::to_string(s.records.size()), 7);
      });
  writePerSequenceTable(
      out, ev, name_w,
      "One-pair errors (frame i-1 -> i, the KITTI error of a one-frame segment; pairs.csv has each): median and "
      "95th percentile of the translation error [m] and the rotation error [deg]",
      "t50    t95    r50    r95", 29, [&](const SequenceEvaluation& s) {
        return pad(fixed(pairQuantile(s, 0.5, false), 3), 6) + " " + pad(fixed(pairQuantile(s, 0.95, false), 3), 6) +
               " " + pad(fixed(pairQuantile(s, 0.5, true), 3), 6) + " " + pad(fixed(pairQuantile(s, 0.95, true), 3), 6);
      });

  writePerSequenceTable(
      out, ev, name_w,
      "One-pair rotation bias: the mean over the pairs of the signed rotation error [deg] about the "
      "trajectory's axes (camera frame: x pitch, y yaw, z roll), estimate against ground truth; a bias adds "
      "up along the trajectory",
      "x       y       z", 29, [&](const SequenceEvaluation& s) {
        const Vec3 b = pairRotationBias(s);
        return pad(fixed(b.x(), 4), 8) + " " + pad(fixed(b.y(), 4), 8) + " " + pad(fixed(b.z(), 4), 8) + " ";
      });

  writePerSequenceTable(
      out, ev, name_w,
      "One-pair rotation tracking: the least-squares slope of the estimated on the true one-pair rotation about "
      "each axis (as above; with an intercept): 1 follows the true motion, 0 ignores it",
      "x       y       z", 29, [&](const SequenceEvaluation& s) {
        const Vec3 k = rotationTrackingSlope(s.frame_errors);
        return pad(fixed(k.x(), 3), 8) + " " + pad(fixed(k.y(), 3), 8) + " " + pad(fixed(k.z(), 3), 8) + " ";
      });
}

// The timing table: time per frame pair and peak memory, one row per method ("-" without timings).
void writeTimingTable(std::ostream& out, const Evaluation& ev, std::size_t name_w) {
  out << "\nTime per frame pair [ms] and peak memory [MiB] (" << kTimingNote << ")\n\n";
  const std::size_t w = 9;
  out << pad("Method", name_w + 1, true) << "|" << pad("median", w) << pad("p90", w) << pad("p99", w) << pad("max", w)
      << pad("pairs", w) << "  |" << pad("peak MiB", w) << " |" << pad("threads", 8) << " | guess\n";
  out << std::string(name_w + 1, '-') << "+" << std::string(5 * w + 2, '-') << "+" << std::string(w + 1, '-') << "+"
      << std::string(9, '-') << "+" << std::string(19, '-') << "\n";
  for (const auto& m : ev.methods) {
    out << pad(m.name, name_w + 1, true) << "|";
    if (!m.timing) {
      out << pad("-", w) << pad("-", w) << pad("-", w) << pad("-", w) << pad("-", w) << "  |" << pad("-", w) << " |"
          << pad("-", 8) << " | -\n";
      continue;
    }
    const MethodTiming& t = *m.timing;
    out << pad(fixed(t.pooled.median_ms, 1), w) << pad(fixed(t.pooled.p90_ms, 1), w)
        << pad(fixed(t.pooled.p99_ms, 1), w) << pad(fixed(t.pooled.max_ms, 1), w)
        << pad(std::to_string(t.pooled.pairs), w) << "  |" << pad(peakText(t), w) << " |"
        << pad(threadsText(t.threads), 8) << " | " << (t.guess.empty() ? "-" : t.guess) << "\n";
  }
}

}  // namespace

std::string formatTable(const Evaluation& ev) {
  const std::size_t name_w = methodNameWidth(ev);
  std::ostringstream out;
  writeTableHeading(out, ev);
  writeMeanTable(out, ev, name_w);
  writeSequenceTables(out, ev, name_w);
  if (anyTiming(ev)) writeTimingTable(out, ev, name_w);
  return trimLineEnds(out.str());
}

std::string formatMarkdownTable(const Evaluation& ev) {
  const bool timing = anyTiming(ev);
  std::ostringstream out;
  out << "t_rel [%] / r_rel [deg/100 m] per sequence and the mean of the sequences (the paper's "
         "Table 1 columns; "
      << ev.options.describeLengths() << ")";
  if (timing) out << "; " << kTimingNote;
  out << ".\n\n| Method |";
  for (const auto& seq : ev.sequences) out << " " << seq << " |";
  out << " Mean |";
  if (timing) out << " ms median | p90 | p99 | max | peak MiB | threads | guess |";
  out << "\n|---|";
  for (std::size_t k = 0; k <= ev.sequences.size(); ++k) out << "---:|";
  if (timing) out << "---:|---:|---:|---:|---:|---:|---|";
  out << "\n";
  auto pair = [](const ErrorMean& m) {
    return " " + fixed(m.t_rel_pct, 2) + " / " + fixed(m.r_rel_deg_per_100m, 2) + " |";
  };
  for (const auto& m : ev.methods) {
    out << "| " << m.name << " |";
    for (const auto& s : m.sequences) out << pair(s.mean);
    out << pair(m.mean_of_sequences);
    if (timing && m.timing) {
      const MethodTiming& t = *m.timing;
      out << " " << fixed(t.pooled.median_ms, 1) << " | " << fixed(t.pooled.p90_ms, 1) << " | "
          << fixed(t.pooled.p99_ms, 1) << " | " << fixed(t.pooled.max_ms, 1) << " | " << peakText(t) << " | "
          << threadsText(t.threads) << " | " << (t.guess.empty() ? "-" : t.guess) << " |";
    } else if (timing) {
      out << " - | - | - | - | - | - | - |";
    }
    out << "\n";
  }
  return out.str();
}

std::string formatTimingsCsv(const Evaluation& ev) {
  std::ostringstream out;
  out << "method,sequence,pairs,median_ms,p90_ms,p99_ms,max_ms,mean_ms,peak_rss_mib,threads,guess\n";
  auto row = [&](const std::string& method, const std::string& seq, const LatencySummary& l, double peak, int threads,
                 const std::string& guess) {
    out << csvField(method) << "," << csvField(seq) << "," << l.pairs << "," << full(l.median_ms, "") << ","
        << full(l.p90_ms, "") << "," << full(l.p99_ms, "") << "," << full(l.max_ms, "") << "," << full(l.mean_ms, "")
        << "," << full(peak, "") << "," << threadsText(threads) << "," << csvField(guess) << "\n";
  };
  for (const auto& m : ev.methods) {
    if (!m.timing) continue;
    for (const SequenceTiming& t : m.timing->sequences)
      row(m.name, t.sequence, t.summary, t.peak_rss_mib, t.threads, t.guess);
    row(m.name, "all", m.timing->pooled, m.timing->peak_rss_mib, m.timing->threads, m.timing->guess);
  }
  return out.str();
}

std::string formatCsv(const Evaluation& ev) {
  std::ostringstream out;
  out << "method,sequence,t_rel_pct,r_rel_deg_per_100m,records,ate_m,frames,path_length_m,"
         "segment_lengths_m,step_frames,precision\n";
  const std::string tail = "," + lengthsList(ev.options, ";") + "," + std::to_string(ev.options.step_frames) + "," +
                           precisionName(ev.options.precision) + "\n";
  for (const auto& m : ev.methods) {
    for (const auto& s : m.sequences) {
      out << csvField(m.name) << "," << csvField(s.sequence) << "," << full(s.mean.t_rel_pct, "") << ","
          << full(s.mean.r_rel_deg_per_100m, "") << "," << s.records.size() << "," << full(s.ate_m, "") << ","
          << s.frames << "," << full(s.path_length_m, "") << tail;
    }
    for (const auto& [label, mean] :
         {std::make_pair("mean_of_sequences", m.mean_of_sequences), std::make_pair("pooled", m.pooled)}) {
      out << csvField(m.name) << "," << label << "," << full(mean.t_rel_pct, "") << ","
          << full(mean.r_rel_deg_per_100m, "") << "," << mean.records << ",,," << tail;
    }
  }
  return out.str();
}

namespace {

using Json = nlohmann::ordered_json;  // keys in the order written

Json number(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

Json jsonMean(const ErrorMean& m) {
  return Json{{"t_rel_pct", number(m.t_rel_pct)},
              {"r_rel_deg_per_100m", number(m.r_rel_deg_per_100m)},
              {"records", m.records},
              {"sequences", m.sequences}};
}

Json jsonPerLength(const MetricOptions& o, const std::vector<ErrorMean>& per_length) {
  Json out = Json::array();
  for (std::size_t k = 0; k < per_length.size(); ++k) {
    const ErrorMean& m = per_length[k];
    out.push_back({{"length_m", number(o.lengths_m[k])},
                   {"t_rel_pct", number(m.t_rel_pct)},
                   {"r_rel_deg_per_100m", number(m.r_rel_deg_per_100m)},
                   {"records", m.records}});
  }
  return out;
}

void addLatency(Json& j, const LatencySummary& l) {
  j["pairs"] = l.pairs;
  j["median_ms"] = number(l.median_ms);
  j["p90_ms"] = number(l.p90_ms);
  j["p99_ms"] = number(l.p99_ms);
  j["max_ms"] = number(l.max_ms);
  j["mean_ms"] = number(l.mean_ms);
}

Json jsonTiming(const std::optional<MethodTiming>& timing) {
  if (!timing) return nullptr;
  Json j = Json::object();
  addLatency(j, timing->pooled);
  j["peak_rss_mib"] = number(timing->peak_rss_mib);
  j["threads"] = timing->threads;
  j["guess"] = timing->guess;
  j["sequences"] = Json::array();
  for (const SequenceTiming& t : timing->sequences) {
    Json s{{"sequence", t.sequence}};
    addLatency(s, t.summary);
    s["peak_rss_mib"] = number(t.peak_rss_mib);
    s["threads"] = t.threads;
    j["sequences"].push_back(s);
  }
  return j;
}

}  // namespace

std::string formatJson(const Evaluation& ev) {
  const MetricOptions& o = ev.options;
  Json out{{"tool", "pwclo_eval"},
           {"metric", "KITTI odometry (devkit evaluate_odometry.cpp)"},
           {"units", {{"t_rel_pct", "%"}, {"r_rel_deg_per_100m", "deg/100 m"}, {"ate_m", "m"}}},
           {"precision", precisionName(o.precision)}};
  out["segment_lengths_m"] = o.lengths_m;
  out["step_frames"] = o.step_frames;
  out["kitti_standard_segments"] = o.isKittiStandard();
  out["segments"] = o.describeLengths();
  out["ground_truth_dir"] = ev.gt_dir;
  out["methods"] = Json::array();
  for (const MethodEvaluation& m : ev.methods) {
    Json sequences = Json::array();
    for (const SequenceEvaluation& s : m.sequences) {
      sequences.push_back({{"sequence", s.sequence},
                           {"t_rel_pct", number(s.mean.t_rel_pct)},
                           {"r_rel_deg_per_100m", number(s.mean.r_rel_deg_per_100m)},
                           {"records", s.records.size()},
                           {"ate_m", number(s.ate_m)},
                           {"frames", s.frames},
                           {"path_length_m", number(s.path_length_m)},
                           {"per_length", jsonPerLength(o, s.per_length)}});
    }
    out["methods"].push_back({{"name", m.name},
                              {"result_dir", m.result_dir},
                              {"sequences", sequences},
                              {"mean_of_sequences", jsonMean(m.mean_of_sequences)},
                              {"pooled", jsonMean(m.pooled)},
                              {"pooled_per_length", jsonPerLength(o, m.pooled_per_length)},
                              {"timing", jsonTiming(m.timing)}});
  }
  // Bytes that are not UTF-8 (a path, a method name) are replaced, never an exception.
  return out.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

std::string formatRecordsCsv(const Evaluation& ev) {
  std::ostringstream out;
  out << "method,sequence,first_frame,last_frame,length_m,t_err_pct,r_err_deg_per_100m,speed_mps\n";
  for (const auto& m : ev.methods) {
    for (const auto& s : m.sequences) {
      for (const SegmentRecord& r : s.records) {
        out << csvField(m.name) << "," << csvField(s.sequence) << "," << r.first_frame << "," << r.last_frame << ","
            << full(r.length_m, "") << "," << full(toPercent(r.t_err_per_m), "") << ","
            << full(toDegPer100m(r.r_err_rad_per_m), "") << "," << full(r.speed_mps, "") << "\n";
      }
    }
  }
  return out.str();
}

std::string formatPairsCsv(const Evaluation& ev) {
  std::ostringstream out;
  out << "method,sequence,frame,relative_t_m,relative_r_deg,position_error_m,distance_m,relative_r_x_deg,"
         "relative_r_y_deg,relative_r_z_deg\n";
  for (const auto& m : ev.methods)
    for (const auto& s : m.sequences)
      for (const FrameError& f : s.frame_errors)
        if (f.frame > 0)
          out << csvField(m.name) << "," << csvField(s.sequence) << "," << f.frame << "," << full(f.relative_t_m, "")
              << "," << full(f.relative_r_deg, "") << "," << full(f.position_error_m, "") << ","
              << full(f.distance_m, "") << "," << full(f.relative_r_axis_deg.x(), "") << ","
              << full(f.relative_r_axis_deg.y(), "") << "," << full(f.relative_r_axis_deg.z(), "") << "\n";
  return out.str();
}

void writeReports(const std::string& out_dir, const Evaluation& ev) {
  namespace fs = std::filesystem;
  // Format everything first: a failure leaves no file at all.
  std::vector<std::pair<const char*, std::string>> files = {
      {"table.txt", formatTable(ev)},   {"table.md", formatMarkdownTable(ev)}, {"metrics.csv", formatCsv(ev)},
      {"metrics.json", formatJson(ev)}, {"records.csv", formatRecordsCsv(ev)}, {"pairs.csv", formatPairsCsv(ev)}};
  if (anyTiming(ev)) files.emplace_back("timings.csv", formatTimingsCsv(ev));
  for (const auto& [name, text] : files) {
    writeFileAtomic((fs::path(out_dir) / name).string(), [&](std::ostream& o) { o << text; });
  }
}

}  // namespace pcl_pwclo
