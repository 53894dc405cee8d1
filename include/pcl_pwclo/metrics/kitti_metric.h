// The KITTI odometry metric (t_rel, r_rel) exactly as the benchmark's development kit computes it
// (evaluate_odometry.cpp; docs/evaluation.md, "The metric, exactly", gives every step).
//
//   records     one per (sequence, start frame f, segment length L): the error of the motion from
//               frame f to the first frame whose ground-truth path distance exceeds d[f] + L
//   averages    per sequence, the mean of sequences (the paper's "mean" column) and the pooled mean
//               over every record (the devkit's stats.txt and the leaderboard), each labelled
//   units       records keep the devkit's units (m/m and rad/m); averages report t_rel in % and
//               r_rel in deg/100 m, as PWCLO-Net's Table 1
//
// Poses are camera-frame KITTI poses (row i = pose of frame i in frame 0's coordinates).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo {

/// How the per-segment errors are rounded.
enum class MetricPrecision {
  kDouble,        ///< double throughout (default; what the Python ports and papers use)
  kDevkitFloat32  ///< the devkit's procedure: its 4x4 double arithmetic, then float32 distances,
                  ///< errors and sums (its records and stats.txt, to the float; metrics/devkit.h)
};

/// "double" or "devkit-float32".
std::string precisionName(MetricPrecision precision);

/// The benchmark's segment lengths 100, 200, ..., 800 m.
std::vector<double> kittiSegmentLengths();

struct MetricOptions {
  std::vector<double> lengths_m = kittiSegmentLengths();  ///< segment lengths L, metres, > 0
  std::size_t step_frames = 10;                           ///< start frames f = 0, step, 2 step...
  MetricPrecision precision = MetricPrecision::kDouble;
  /// evaluateFolders: compare against every gt_stride-th ground-truth pose from frame 0 (results of
  /// pwclo_odometry --stride N: a lower frame rate); the start-frame step counts the poses kept.
  std::size_t gt_stride = 1;

  /// True for the benchmark's setting (100..800 m, step 10): outputs that differ say so.
  bool isKittiStandard() const;
  /// "100..800 m (KITTI)" or, e.g., "10,20,...,80 m (not the KITTI benchmark's 100..800 m)".
  std::string describeLengths() const;
  /// Throws pcl_pwclo::Error for an empty, non-positive or non-finite length, step 0 or gt_stride 0.
  void validate() const;
};

/// One record: the error of one segment. Units as the devkit: t_err in m/m, r_err in rad/m.
struct SegmentRecord {
  std::size_t first_frame = 0;
  std::size_t last_frame = 0;
  double length_m = 0.0;         ///< the nominal L (the divisor), not the distance travelled
  double t_err_per_m = 0.0;      ///< |t(E)| / L
  double r_err_rad_per_m = 0.0;  ///< angle(E) / L
  double speed_mps = 0.0;        ///< L / (0.1 s (last - first + 1)), the devkit's 10 Hz speed
};

/// Step 1: d[0] = 0, d[i] = d[i-1] + |t(i) - t(i-1)| along the ground truth. In devkit precision
/// the differences, norms and the running sum are float32, as trajectoryDistances() there.
std::vector<double> trajectoryDistances(const std::vector<SE3>& gt,
                                        MetricPrecision precision = MetricPrecision::kDouble);

/// Steps 2-6: every record of one sequence, in the devkit's order (start frame, then length).
/// `gt` and `result` must have the same size (throws pcl_pwclo::Error naming both counts).
/// The segment end is found by a forward scan per length over the monotonic distances, so the
/// whole sequence costs O(frames x lengths).
std::vector<SegmentRecord> segmentErrors(const std::vector<SE3>& gt, const std::vector<SE3>& result,
                                         const MetricOptions& options = {});

/// The error E = dP^-1 dG of one segment (step 4) reduced to (|t(E)|, angle(E) in rad) (step 5),
/// before the division by L. dG = G_f^-1 G_last, dP = P_f^-1 P_last. In devkit precision it is
/// devkitSegmentError() (metrics/devkit.h).
struct SegmentError {
  double t_m = 0.0;
  double r_rad = 0.0;
};
SegmentError segmentError(const SE3& gt_first, const SE3& gt_last, const SE3& result_first, const SE3& result_last,
                          MetricPrecision precision = MetricPrecision::kDouble);

// ---- averages --------------------------------------------------------------------------------

/// A mean over some records, in the paper's units. No records means "no value" (the numbers are
/// NaN), never 0.
struct ErrorMean {
  double t_rel_pct = 0.0;           ///< mean t_err x 100, in %
  double r_rel_deg_per_100m = 0.0;  ///< mean r_err x 180/pi x 100, in deg/100 m
  std::size_t records = 0;          ///< how many records lie under the mean
  std::size_t sequences = 0;        ///< how many sequences lie under it (1 for a per-sequence mean)
  bool hasValue() const { return records > 0; }
};

/// The mean of records: the per-sequence value, or (over the records of several sequences) the
/// pooled value. `sequences` is set to 1; the caller sets it for a pooled mean.
/// In devkit precision the sums are float32 in record order, as saveStats() there.
ErrorMean meanOfRecords(const std::vector<SegmentRecord>& records,
                        MetricPrecision precision = MetricPrecision::kDouble);

/// The mean of the records of one segment length (|length - L| < 1 m, as the devkit); no value
/// when fewer than 3 records exist (the devkit's plots need at least 3).
ErrorMean meanOfLength(const std::vector<SegmentRecord>& records, double length_m,
                       MetricPrecision precision = MetricPrecision::kDouble);

/// The arithmetic mean of the per-sequence values that have one (sequences without records are
/// left out; `sequences` counts those averaged). This is the paper's "Mean on 07-10" column.
ErrorMean meanOfSequences(const std::vector<ErrorMean>& per_sequence);

/// Unit conversions: fraction -> %, rad/m -> deg/100 m.
double toPercent(double fraction);
double toDegPer100m(double rad_per_m);

}  // namespace pcl_pwclo
