// The KITTI odometry metric; the step numbers are those of docs/evaluation.md ("The metric,
// exactly"), which follow the devkit's evaluate_odometry.cpp (trajectoryDistances,
// lastFrameFromSegmentLength, calcSequenceErrors, rotationError, translationError, saveStats,
// saveErrorPlots).
#include "pcl_pwclo/metrics/kitti_metric.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "pcl_pwclo/metrics/devkit.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {

std::string precisionName(MetricPrecision precision) {
  return precision == MetricPrecision::kDouble ? "double" : "devkit-float32";
}

std::vector<double> kittiSegmentLengths() {
  return {100, 200, 300, 400, 500, 600, 700, 800};
}

bool MetricOptions::isKittiStandard() const {
  return lengths_m == kittiSegmentLengths() && step_frames == 10;
}

std::string MetricOptions::describeLengths() const {
  std::ostringstream s;
  if (lengths_m == kittiSegmentLengths()) {
    s << "100..800 m";
  } else {
    for (std::size_t i = 0; i < lengths_m.size(); ++i) s << (i ? "," : "") << lengths_m[i];
    s << " m";
  }
  s << ", start every " << step_frames << " frames";
  if (!isKittiStandard()) s << " (NOT the KITTI benchmark's 100..800 m, every 10 frames)";
  return s.str();
}

void MetricOptions::validate() const {
  if (lengths_m.empty()) throw Error("segment lengths: none given; use e.g. --lengths 100,200,300");
  for (double L : lengths_m) {
    if (!(std::isfinite(L) && L > 0.0)) {
      throw Error("segment length " + std::to_string(L) +
                  " m: lengths must be positive and finite (the KITTI ones are 100,200,...,800)");
    }
  }
  if (step_frames == 0) throw Error("start-frame step 0: the step must be at least 1 (KITTI: 10)");
  if (gt_stride == 0)
    throw Error("ground-truth stride 0: give 1 (every pose) or N (every N-th, for pwclo_odometry --stride N)");
}

double toPercent(double fraction) {
  return fraction * 100.0;
}
double toDegPer100m(double rad_per_m) {
  return rad_per_m * (180.0 / M_PI) * 100.0;
}

// ---- step 1: distances along the ground truth --------------------------------------------------

std::vector<double> trajectoryDistances(const std::vector<SE3>& gt, MetricPrecision precision) {
  std::vector<double> dist;
  dist.reserve(gt.size());
  if (gt.empty()) return dist;
  dist.push_back(0.0);
  if (precision == MetricPrecision::kDouble) {
    for (std::size_t i = 1; i < gt.size(); ++i) {
      const Vec3 step = gt[i].topRightCorner<3, 1>() - gt[i - 1].topRightCorner<3, 1>();
      dist.push_back(dist.back() + step.norm());
    }
  } else {
    // Devkit: float dx = P1 - P2 (double difference rounded), dist[i-1] + sqrt(float) in float.
    float running = 0.0f;
    for (std::size_t i = 1; i < gt.size(); ++i) {
      const float dx = static_cast<float>(gt[i - 1](0, 3) - gt[i](0, 3));
      const float dy = static_cast<float>(gt[i - 1](1, 3) - gt[i](1, 3));
      const float dz = static_cast<float>(gt[i - 1](2, 3) - gt[i](2, 3));
      running = running + std::sqrt(dx * dx + dy * dy + dz * dz);
      dist.push_back(running);
    }
  }
  return dist;
}

// ---- steps 4-5: the error of one segment -----------------------------------------------------

SegmentError segmentError(const SE3& gt_first, const SE3& gt_last, const SE3& result_first, const SE3& result_last,
                          MetricPrecision precision) {
  // The devkit's procedure, its products and roundings (metrics/devkit.h).
  if (precision == MetricPrecision::kDevkitFloat32) {
    return devkitSegmentError(gt_first, gt_last, result_first, result_last);
  }
  // Step 4: dG = G_f^-1 G_last, dP = P_f^-1 P_last (general inverses, as the devkit's Matrix::inv).
  const SE3 dG = relative(gt_first, gt_last);
  const SE3 dP = relative(result_first, result_last);
  // E = dP^-1 dG. With dP = [A b; 0 1]: E = [I + A^-1 (A_G - A), A^-1 (b_G - b)]. Evaluating it
  // in this (algebraically identical) form keeps the small differences instead of cancelling two
  // large products: E is exactly the identity when dP == dG, and the trace near 3 is accurate.
  const Mat3 A_inv = dP.topLeftCorner<3, 3>().inverse();
  const Mat3 D = A_inv * (dG.topLeftCorner<3, 3>() - dP.topLeftCorner<3, 3>());
  const Vec3 t = A_inv * (dG.topRightCorner<3, 1>() - dP.topRightCorner<3, 1>());
  // Step 5: acos(clamp((trace(R_E) - 1) / 2, -1, 1)), trace(R_E) = 3 + trace(D).
  SegmentError e;
  e.r_rad = std::acos(std::clamp(1.0 + 0.5 * D.trace(), -1.0, 1.0));
  e.t_m = t.norm();
  return e;
}

// ---- steps 2-6: every record of a sequence ---------------------------------------------------

std::vector<SegmentRecord> segmentErrors(const std::vector<SE3>& gt, const std::vector<SE3>& result,
                                         const MetricOptions& options) {
  options.validate();
  if (gt.size() != result.size()) {
    throw Error("the result has " + std::to_string(result.size()) + " poses but the ground truth " +
                std::to_string(gt.size()) +
                "; the KITTI metric needs one result pose per "
                "ground-truth frame (row i = frame i)");
  }
  const bool devkit = options.precision == MetricPrecision::kDevkitFloat32;
  const std::vector<double> dist = trajectoryDistances(gt, options.precision);
  const std::size_t n = gt.size();
  // Step 3 as a forward scan: d[f] + L never decreases with f, so the first index beyond it
  // (`last[k]` for length k) only moves forward; the whole sequence is O(n x lengths).
  std::vector<std::size_t> last(options.lengths_m.size(), 0);
  std::vector<SegmentRecord> records;
  records.reserve((n / options.step_frames + 1) * options.lengths_m.size());

  for (std::size_t f = 0; f < n; f += options.step_frames) {
    for (std::size_t k = 0; k < options.lengths_m.size(); ++k) {
      const double L = devkit ? static_cast<float>(options.lengths_m[k]) : options.lengths_m[k];
      // "first index i with d[i] > d[f] + L", strictly; the devkit adds and compares in float.
      const double threshold =
          devkit ? static_cast<double>(static_cast<float>(dist[f]) + static_cast<float>(L)) : dist[f] + L;
      std::size_t& i = last[k];
      i = std::max(i, f);
      while (i < n && !(dist[i] > threshold)) ++i;
      if (i == n) continue;  // the sequence is not long enough for this (f, L): no record

      const SegmentError e = segmentError(gt[f], gt[i], result[f], result[i], options.precision);
      SegmentRecord r;
      r.first_frame = f;
      r.last_frame = i;
      r.length_m = L;
      // Step 6: divide by the nominal L; speed assumes 10 Hz.
      const double frames = static_cast<double>(i - f + 1);
      if (devkit) {
        const float Lf = static_cast<float>(L);
        r.t_err_per_m = static_cast<float>(e.t_m) / Lf;
        r.r_err_rad_per_m = static_cast<float>(e.r_rad) / Lf;
        r.speed_mps = static_cast<float>(L / (0.1 * static_cast<float>(frames)));
      } else {
        r.t_err_per_m = e.t_m / L;
        r.r_err_rad_per_m = e.r_rad / L;
        r.speed_mps = L / (0.1 * frames);
      }
      records.push_back(r);
    }
  }
  return records;
}

// ---- averages --------------------------------------------------------------------------------

namespace {

ErrorMean noValue() {
  ErrorMean m;
  m.t_rel_pct = m.r_rel_deg_per_100m = std::numeric_limits<double>::quiet_NaN();
  return m;
}

// The mean of the records that `keep` selects; float32 sums in devkit precision (saveStats).
template <typename Keep>
ErrorMean meanWhere(const std::vector<SegmentRecord>& records, MetricPrecision precision, Keep keep) {
  double t_sum = 0.0, r_sum = 0.0;
  float t_sum_f = 0.0f, r_sum_f = 0.0f;
  std::size_t count = 0;
  for (const SegmentRecord& r : records) {
    if (!keep(r)) continue;
    t_sum += r.t_err_per_m;
    r_sum += r.r_err_rad_per_m;
    t_sum_f += static_cast<float>(r.t_err_per_m);
    r_sum_f += static_cast<float>(r.r_err_rad_per_m);
    ++count;
  }
  if (count == 0) return noValue();
  ErrorMean m;
  m.records = count;
  m.sequences = 1;
  if (precision == MetricPrecision::kDouble) {
    m.t_rel_pct = toPercent(t_sum / static_cast<double>(count));
    m.r_rel_deg_per_100m = toDegPer100m(r_sum / static_cast<double>(count));
  } else {
    const float num = static_cast<float>(count);
    m.t_rel_pct = toPercent(t_sum_f / num);
    m.r_rel_deg_per_100m = toDegPer100m(r_sum_f / num);
  }
  return m;
}

}  // namespace

ErrorMean meanOfRecords(const std::vector<SegmentRecord>& records, MetricPrecision precision) {
  return meanWhere(records, precision, [](const SegmentRecord&) { return true; });
}

ErrorMean meanOfLength(const std::vector<SegmentRecord>& records, double length_m, MetricPrecision precision) {
  // saveErrorPlots(): records with |len - L| < 1, kept only when there are at least 3.
  ErrorMean m =
      meanWhere(records, precision, [&](const SegmentRecord& r) { return std::abs(r.length_m - length_m) < 1.0; });
  if (m.records < 3) return noValue();
  return m;
}

ErrorMean meanOfSequences(const std::vector<ErrorMean>& per_sequence) {
  double t = 0.0, r = 0.0;
  ErrorMean m;
  for (const ErrorMean& s : per_sequence) {
    if (!s.hasValue()) continue;  // a sequence without records has no value: never a 0
    t += s.t_rel_pct;
    r += s.r_rel_deg_per_100m;
    m.records += s.records;
    ++m.sequences;
  }
  if (m.sequences == 0) return noValue();
  m.t_rel_pct = t / static_cast<double>(m.sequences);
  m.r_rel_deg_per_100m = r / static_cast<double>(m.sequences);
  return m;
}

}  // namespace pcl_pwclo
