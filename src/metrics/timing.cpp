#include "pcl_pwclo/metrics/timing.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/file_io.h"
#include "pcl_pwclo/util/logging.h"

namespace pcl_pwclo {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream s(line);
  for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
  return cells;
}

// The total_ms column of pwclo_odometry's NN_timings.csv, frames 1.. (frame 0: preprocessing only).
std::vector<double> readPairTimes(const std::string& path) {
  std::istringstream in(readFileBytes(path));
  std::string line;
  if (!std::getline(in, line)) throw Error(path + ": empty; expected pwclo_odometry's NN_timings.csv (rerun it)");
  const std::vector<std::string> header = splitCsv(line);
  std::size_t column = header.size();
  for (std::size_t c = 0; c < header.size(); ++c)
    if (header[c] == "total_ms") column = c;
  if (column == header.size()) {
    throw Error(where(path, 1) + ": no total_ms column in the header '" + line +
                "'; expected pwclo_odometry's NN_timings.csv (frame,preprocess_ms,register_ms,total_ms,converged)");
  }
  std::vector<double> ms;
  std::size_t line_number = 1, rows = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    const std::vector<std::string> cells = splitCsv(line);
    std::vector<double> value;
    if (cells.size() <= column || !parseNumbers(cells[column], value) || value.size() != 1 ||
        !std::isfinite(value[0]) || value[0] < 0) {
      throw Error(where(path, line_number) + ": '" + line + "' has no valid total_ms (a finite time >= 0 in column " +
                  std::to_string(column + 1) + "); rerun pwclo_odometry for this sequence");
    }
    if (rows++ > 0) ms.push_back(value[0]);
  }
  return ms;
}

// The keys of NN_summary.txt that the table shows ("key value" lines; others are ignored).
void readSummary(const std::string& path, SequenceTiming& t) {
  std::istringstream in(readFileBytes(path));
  std::size_t line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    std::istringstream words(line);
    std::string key, value;
    words >> key >> value;
    try {
      if (key == "peak_rss_mib")
        t.peak_rss_mib = std::stod(value);
      else if (key == "threads")
        t.threads = std::stoi(value);
      else if (key == "guess")
        t.guess = value;
    } catch (const std::exception&) {
      throw Error(where(path, line_number) + ": '" + line + "': the value of " + key +
                  " is not a number; rerun pwclo_odometry for this sequence");
    }
  }
}

}  // namespace

std::optional<MethodTiming> readMethodTiming(const std::string& dir, const std::vector<std::string>& sequences) {
  std::vector<std::string> missing;
  MethodTiming m;
  std::vector<double> all;
  for (const std::string& seq : sequences) {
    const fs::path csv = fs::path(dir) / (seq + "_timings.csv"), summary = fs::path(dir) / (seq + "_summary.txt");
    std::error_code ec;
    if (!fs::exists(csv, ec)) {
      missing.push_back(seq);
      continue;
    }
    SequenceTiming t;
    t.sequence = seq;
    t.pair_ms = readPairTimes(csv.string());
    t.summary = summarizeLatencies(t.pair_ms);
    if (fs::exists(summary, ec)) readSummary(summary.string(), t);
    all.insert(all.end(), t.pair_ms.begin(), t.pair_ms.end());
    m.sequences.push_back(std::move(t));
  }
  if (m.sequences.empty()) return std::nullopt;
  if (!missing.empty()) {
    std::string list;
    for (const std::string& s : missing) list += (list.empty() ? "" : ", ") + s;
    warn(dir + ": no NN_timings.csv for sequence(s) " + list +
         ": the time per pair of this method is left out of the table (rerun pwclo_odometry for them)");
    return std::nullopt;
  }
  m.pooled = summarizeLatencies(std::move(all));
  m.threads = m.sequences.front().threads;
  m.guess = m.sequences.front().guess;
  for (const SequenceTiming& t : m.sequences) {
    if (std::isfinite(t.peak_rss_mib) && !(t.peak_rss_mib <= m.peak_rss_mib)) m.peak_rss_mib = t.peak_rss_mib;
    if (t.threads != m.threads) m.threads = -1;
    if (t.guess != m.guess) m.guess = "mixed";
  }
  return m;
}

}  // namespace pcl_pwclo
