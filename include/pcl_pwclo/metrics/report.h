// An evaluation as text: the table in the layout of PWCLO-Net's Table 1, CSV, JSON and the list of
// records. Every file is written atomically (writeFileAtomic), so none is ever half-written.
#pragma once

#include <string>

#include "pcl_pwclo/metrics/evaluation.h"

namespace pcl_pwclo {

/// The table: a row per method, t_rel [%] and r_rel [deg/100 m] per sequence, then the mean of
/// sequences and the pooled mean; a second block with ATE [m] and the record counts; a third,
/// when any method has timings, with the time per frame pair (median, p90, p99, max over every
/// pair), peak memory, threads and guess. The header names the units, the lengths (saying so when
/// they are not KITTI's) and the precision.
std::string formatTable(const Evaluation& ev);

/// table.md: the comparison in one Markdown table, a row per method: "t_rel / r_rel" per sequence,
/// the mean of sequences and, when any method has timings, ms per pair (median, p90, p99, max),
/// peak MiB, threads and guess.
std::string formatMarkdownTable(const Evaluation& ev);

/// timings.csv: per method a row per sequence and a row "all" (every pair pooled). Columns:
/// method, sequence, pairs, median_ms, p90_ms, p99_ms, max_ms, mean_ms, peak_rss_mib, threads, guess.
std::string formatTimingsCsv(const Evaluation& ev);

/// metrics.csv: one row per (method, sequence), then per method the rows "mean_of_sequences" and
/// "pooled". Columns: method, sequence, t_rel_pct, r_rel_deg_per_100m, records, ate_m, frames,
/// path_length_m, segment_lengths_m, step_frames, precision. No value = empty cell.
std::string formatCsv(const Evaluation& ev);

/// metrics.json: the same, plus the units, the options and the per-length means.
std::string formatJson(const Evaluation& ev);

/// records.csv: every record (method, sequence, first_frame, last_frame, length_m, t_err_pct,
/// r_err_deg_per_100m, speed_mps).
std::string formatRecordsCsv(const Evaluation& ev);
/// Every pair (frame i-1 -> i) of every method and sequence: its one-frame relative errors.
std::string formatPairsCsv(const Evaluation& ev);

/// Writes table.txt, table.md, metrics.csv, metrics.json (with each method's timing, or null),
/// records.csv and pairs.csv into `out_dir`, and timings.csv when any method has timings (all
/// atomically).
void writeReports(const std::string& out_dir, const Evaluation& ev);

}  // namespace pcl_pwclo
