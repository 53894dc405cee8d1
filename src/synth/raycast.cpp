#include "synth/raycast.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_pwclo::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// A body within range this frame.
struct Candidate {
  std::uint32_t body;
  BodyPose pose;    // at the frame time
  bool per_column;  // a moving body in a rolling-shutter scan: posed at each column's time
};

/// A candidate in one column's bucket.
struct Entry {
  float t_min, el_lo, el_hi;
  std::uint32_t candidate;
  bool operator<(const Entry& o) const { return t_min < o.t_min || (t_min == o.t_min && candidate < o.candidate); }
};

/// The nearest surface a ray has met so far.
struct RayHit {
  double t;
  float reflectivity = 0.0f;
  double cos_incidence = 1.0;
  std::uint32_t label = kLabelStatic;
  bool hit = false, no_return = false, retro = false;
};

/// Whether a hit at (u along the facade, v up) falls on a window of the facade grid.
bool onWindow(double u, double v, double period_u, double period_v) {
  const double fu = u / period_u - std::floor(u / period_u);
  if (v < 0.4) return false;
  if (v < 2.6) return fu > 0.25 && fu < 0.75;  // shop windows on the ground floor
  const double fv = v / period_v - std::floor(v / period_v);
  return fu > 0.25 && fu < 0.75 && fv > 0.3 && fv < 0.8;
}

/// Intersects the ray (body frame) with every part of a body, keeping the nearest hit.
void hitBody(const Scene& scene, const Body& body, const Vec3& o, const Vec3& d, Rng& rng, RayHit& best) {
  for (std::uint32_t i = 0; i < body.part_count; ++i) {
    const Part& part = scene.parts()[body.first_part + i];
    ShapeHit h;
    if (!intersect(part, o, d, h) || h.t >= best.t) continue;
    double t = h.t;
    double cos_inc = std::abs(h.normal.dot(d));
    float refl = part.reflectivity;
    bool no_return = false;
    switch (part.surface) {
      case Surface::Vegetation: {
        // Exponential free path inside the foliage; some rays cross it without a return.
        const double pass = rng.uniform(), depth = -part.param_a * std::log(1.0 - rng.uniform());
        if (pass < part.param_b || h.t + depth >= h.t_exit) continue;
        t = h.t + depth;
        cos_inc = rng.uniform(0.3, 1.0);
        break;
      }
      case Surface::Windows:
        if (std::abs(h.normal.z()) < 0.5) {
          const Vec3 p = o + h.t * d;
          const double u = std::abs(h.normal.y()) > 0.5 ? p.x() : p.y();
          if (onWindow(u, p.z(), part.param_a, part.param_b)) {
            if (rng.uniform() < 0.5) {
              no_return = true;  // glass
            } else {
              t += rng.uniform(0.3, 3.0);  // the room behind
              refl = 0.3f;
            }
          }
        }
        break;
      case Surface::CarGlass:
        if (rng.uniform() < 0.5) no_return = true;
        break;
      default:
        break;
    }
    if (t >= best.t) continue;
    best.t = t;
    best.hit = true;
    best.no_return = no_return;
    best.reflectivity = refl;
    best.cos_incidence = cos_inc;
    best.label = body.label;
    best.retro = part.surface == Surface::Retro;
  }
}

/// One frame's scan, step by step: candidates within range, their buckets by column, then each
/// column's rays, one per beam (objects near to far, then the ground), then the hits turned into
/// points.
class FrameCast {
 public:
  FrameCast(const Scene& scene, const SensorModel& sensor, const EgoTrajectory& ego, std::size_t frame, Rng& rng)
      : scene_(scene),
        sensor_(sensor),
        cfg_(sensor.config()),
        ego_(ego),
        rng_(rng),
        B(sensor.beams()),
        time_(static_cast<double>(frame) * ego.period()),
        T_frame_(ego.frame(frame)),
        T_frame_inv_(inverse(T_frame_)),
        dir_(static_cast<std::size_t>(B)),
        best_(static_cast<std::size_t>(B)),
        rows_(static_cast<std::size_t>(B)),
        row_labels_(static_cast<std::size_t>(B)) {
    measureSweep();
    collectCandidates();
    fillBuckets();
  }

  /// Casts column k and keeps its points.
  void column(int k) {
    const double t_k = time_ + (cfg_.rolling_shutter ? sensor_.columnTimeOffset(k) : 0.0);
    const SE3 T_k = cfg_.rolling_shutter ? ego_.at(t_k) : T_frame_;
    const Mat3 R_k = T_k.block<3, 3>(0, 0);
    const Vec3 o_k = T_k.block<3, 1>(0, 3);
    for (int b = 0; b < B; ++b) {
      dir_[b] = R_k * sensor_.direction(b, k);
      best_[b] = RayHit{cfg_.max_range_m};
    }
    hitBodies(k, t_k, o_k);
    hitGround(o_k);
    emitPoints(k, o_k);
  }

  ScanOutput finish() {
    ScanOutput out;
    std::size_t n = 0;
    for (const auto& l : row_labels_) n += l.size();
    out.scan.resize(static_cast<Eigen::Index>(n), 4);
    out.labels.reserve(n);
    float* dst = out.scan.data();
    for (int b = 0; b < B; ++b) {
      dst = std::copy(rows_[b].begin(), rows_[b].end(), dst);
      out.labels.insert(out.labels.end(), row_labels_[b].begin(), row_labels_[b].end());
    }
    return out;
  }

 private:
  /// How far the sensor moves and turns within a rolling-shutter sweep: it widens every bucket.
  void measureSweep() {
    if (!cfg_.rolling_shutter) return;
    for (double dt : {-0.5 * cfg_.period_s, 0.5 * cfg_.period_s}) {
      const SE3 T = ego_.at(time_ + dt);
      margin_dist_ = std::max(margin_dist_, (T.block<3, 1>(0, 3) - T_frame_.block<3, 1>(0, 3)).norm());
      margin_angle_ = std::max(margin_angle_, rotationAngle(compose(T_frame_inv_, T)));
    }
  }

  /// Static bodies near the sensor, moving bodies posed at the frame time.
  void collectCandidates() {
    std::vector<std::uint32_t> near;
    scene_.staticBodiesNear(T_frame_.block<2, 1>(0, 3), cfg_.max_range_m + margin_dist_, near);
    cands_.reserve(near.size() + scene_.movingBodies().size());
    for (std::uint32_t b : near) cands_.push_back({b, scene_.bodies()[b].pose, false});
    for (std::uint32_t b : scene_.movingBodies()) {
      cands_.push_back({b, scene_.pose(b, time_), cfg_.rolling_shutter});
    }
    column_pose_.resize(cands_.size());
    column_pose_k_.assign(cands_.size(), -1);
  }

  /// The columns (and elevation band) each candidate's bounding sphere covers, near to far.
  void fillBuckets() {
    const int N = sensor_.columns();
    const double column_width = 2.0 * kPi / N;
    const Mat3 R_frame = T_frame_.block<3, 3>(0, 0);
    const Vec3 o_frame = T_frame_.block<3, 1>(0, 3);
    buckets_.resize(static_cast<std::size_t>(N));
    for (std::uint32_t c = 0; c < cands_.size(); ++c) {
      const Candidate& cand = cands_[c];
      const Body& body = scene_.bodies()[cand.body];
      double r = body.sphere_radius + margin_dist_;
      if (cand.per_column) {  // it moves during the sweep
        const BodyPose a = scene_.pose(cand.body, time_ - 0.5 * cfg_.period_s);
        const BodyPose z = scene_.pose(cand.body, time_ + 0.5 * cfg_.period_s);
        r += std::max((a.position - cand.pose.position).norm(), (z.position - cand.pose.position).norm());
      }
      const Vec3 v = R_frame.transpose() * (cand.pose.toWorld(body.sphere_center) - o_frame);
      const double dist = v.norm();
      if (dist - r > cfg_.max_range_m) continue;
      Entry e{0.0f, static_cast<float>(-kPi), static_cast<float>(kPi), c};
      int k0 = 0, k1 = N - 1;
      if (dist > r + 1e-3) {
        const double half = std::asin(r / dist) + margin_angle_;
        const double el = std::asin(std::clamp(v.z() / dist, -1.0, 1.0));
        e.t_min = static_cast<float>(dist - r);
        e.el_lo = static_cast<float>(el - half);
        e.el_hi = static_cast<float>(el + half);
        const double kc = (kPi - std::atan2(v.y(), v.x())) / column_width - 0.5;
        const double span = half / column_width + 1.0;
        if (2.0 * span < N) {
          k0 = static_cast<int>(std::floor(kc - span));
          k1 = static_cast<int>(std::ceil(kc + span));
        }
      }
      for (int k = k0; k <= k1; ++k) buckets_[static_cast<std::size_t>(((k % N) + N) % N)].push_back(e);
    }
    for (auto& bucket : buckets_) std::sort(bucket.begin(), bucket.end());
  }

  /// The column's rays against its bucket, nearest bodies first, until no ray can find nearer.
  void hitBodies(int k, double t_k, const Vec3& o_k) {
    double farthest = cfg_.max_range_m;
    for (const Entry& e : buckets_[static_cast<std::size_t>(k)]) {
      if (e.t_min >= farthest) break;
      const Candidate& cand = cands_[e.candidate];
      const BodyPose* pose = &cand.pose;
      if (cand.per_column) {
        if (column_pose_k_[e.candidate] != k) {
          column_pose_[e.candidate] = scene_.pose(cand.body, t_k);
          column_pose_k_[e.candidate] = k;
        }
        pose = &column_pose_[e.candidate];
      }
      const Body& body = scene_.bodies()[cand.body];
      const Vec3 o_b = pose->toBody(o_k);
      for (int b = 0; b < B; ++b) {
        const double el = sensor_.elevation(b);
        if (el < e.el_lo || el > e.el_hi || best_[b].t <= e.t_min) continue;
        hitBody(scene_, body, o_b, pose->directionToBody(dir_[b]), rng_, best_[b]);
      }
      farthest = 0.0;
      for (int b = 0; b < B; ++b) farthest = std::max(farthest, best_[b].t);
    }
  }

  /// The ground, traced only up to the nearest body hit.
  void hitGround(const Vec3& o_k) {
    for (int b = 0; b < B; ++b) {
      double t;
      if (!scene_.ground().intersect(o_k, dir_[b], best_[b].t, t)) continue;
      const Vec3 p = o_k + t * dir_[b];
      RayHit& h = best_[b];
      h.t = t;
      h.hit = true;
      h.no_return = false;
      h.retro = false;
      h.reflectivity = scene_.ground().reflectivity(p.x(), p.y());
      h.cos_incidence = std::abs(dir_[b].z());
      h.label = kLabelGround;
    }
  }

  /// Hits to points: drop-outs, range limits, noise, reflectance; rolling-shutter points are
  /// re-expressed in the sensor frame at the frame time.
  void emitPoints(int k, const Vec3& o_k) {
    for (int b = 0; b < B; ++b) {
      const RayHit& h = best_[b];
      if (!h.hit || h.no_return) continue;
      const double u_drop = rng_.uniform(), noise = rng_.normal(), i_noise = rng_.normal(), u_dark = rng_.uniform();
      if (h.t < cfg_.min_range_m || u_drop < cfg_.dropout) continue;
      // Dark or grazing surfaces return less far: from the dark-target range (HDL-64E: 40 m;
      // its datasheet: ~50 m for 10 % pavement) up to the bright-target one (120 m).
      const double effective = h.retro ? 1.0 : h.reflectivity * std::sqrt(h.cos_incidence);
      const double dark = std::min(cfg_.dark_range_m, cfg_.max_range_m);
      const double range_limit = dark + (cfg_.max_range_m - dark) * std::clamp(effective / 0.4, 0.0, 1.0);
      if (h.t > range_limit) continue;
      if (h.reflectivity < 0.15f && u_dark < 0.3 * (1.0 - h.cos_incidence)) continue;
      const double r = h.t + cfg_.range_noise_m * noise;
      const double shade = h.retro ? 0.6 + 0.4 * h.cos_incidence : h.cos_incidence;
      const double intensity = std::clamp(h.reflectivity * shade * std::exp(-0.004 * h.t) + 0.02 * i_noise, 0.0, 1.0);
      Vec3 p;
      if (cfg_.rolling_shutter && !cfg_.rolling_shutter_raw) {
        p = T_frame_inv_.block<3, 3>(0, 0) * (o_k + r * dir_[b]) + T_frame_inv_.block<3, 1>(0, 3);
      } else {
        p = r * sensor_.direction(b, k);
      }
      auto& row = rows_[b];
      row.push_back(static_cast<float>(p.x()));
      row.push_back(static_cast<float>(p.y()));
      row.push_back(static_cast<float>(p.z()));
      row.push_back(static_cast<float>(intensity));
      row_labels_[b].push_back(h.label);
    }
  }

  const Scene& scene_;
  const SensorModel& sensor_;
  const SensorConfig& cfg_;
  const EgoTrajectory& ego_;
  Rng& rng_;
  const int B;  // beams
  const double time_;
  const SE3 T_frame_, T_frame_inv_;
  double margin_dist_ = 0.0, margin_angle_ = 0.0;
  std::vector<Candidate> cands_;
  std::vector<std::vector<Entry>> buckets_;
  std::vector<BodyPose> column_pose_;  // moving bodies posed at the current column's time
  std::vector<int> column_pose_k_;
  std::vector<Vec3> dir_;  // per beam, the current column's ray
  std::vector<RayHit> best_;
  std::vector<std::vector<float>> rows_;  // per beam: x y z reflectance
  std::vector<std::vector<std::uint32_t>> row_labels_;
};

}  // namespace

ScanOutput RayCaster::scan(const EgoTrajectory& ego, std::size_t frame, Rng& rng) const {
  FrameCast cast(scene_, sensor_, ego, frame, rng);
  for (int k = 0; k < sensor_.columns(); ++k) cast.column(k);
  return cast.finish();
}

bool RayCaster::castMovingOnly(const Vec3& o, const Vec3& d, double time_s, double& t, std::uint32_t& label) const {
  double best = std::numeric_limits<double>::infinity();
  for (std::uint32_t b : scene_.movingBodies()) {
    const Body& body = scene_.bodies()[b];
    const BodyPose pose = scene_.pose(b, time_s);
    const Vec3 ob = pose.toBody(o), db = pose.directionToBody(d);
    for (std::uint32_t i = 0; i < body.part_count; ++i) {
      ShapeHit h;
      if (intersect(scene_.parts()[body.first_part + i], ob, db, h) && h.t < best) {
        best = h.t;
        label = body.label;
      }
    }
  }
  t = best;
  return best < std::numeric_limits<double>::infinity();
}

}  // namespace pcl_pwclo::synth
