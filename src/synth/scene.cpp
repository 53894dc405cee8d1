#include "synth/scene.h"

#include <algorithm>
#include <cmath>

namespace pcl_pwclo::synth {

std::uint32_t Scene::add(const std::vector<Part>& parts, Body body) {
  body.first_part = static_cast<std::uint32_t>(parts_.size());
  body.part_count = static_cast<std::uint32_t>(parts.size());
  Vec3 lo = parts.front().lo, hi = parts.front().hi;
  for (const auto& p : parts) {
    lo = lo.cwiseMin(p.lo);
    hi = hi.cwiseMax(p.hi);
    parts_.push_back(p);
  }
  body.sphere_center = 0.5 * (lo + hi);
  body.sphere_radius = 0.5 * (hi - lo).norm();
  bodies_.push_back(body);
  return static_cast<std::uint32_t>(bodies_.size() - 1);
}

std::uint32_t Scene::addStatic(const std::vector<Part>& parts, const Vec2& xy, double yaw, double base_z) {
  Body body;
  body.pose.position = Vec3(xy.x(), xy.y(), base_z);
  body.pose.cos_yaw = std::cos(yaw);
  body.pose.sin_yaw = std::sin(yaw);
  return add(parts, body);
}

std::uint32_t Scene::addMoving(const std::vector<Part>& parts, const Motion& motion) {
  Body body;
  body.motion = static_cast<int>(motions_.size());
  body.label = kLabelMovingFirst + static_cast<std::uint32_t>(moving_.size());
  motions_.push_back(motion);
  const std::uint32_t index = add(parts, body);
  moving_.push_back(index);
  return index;
}

std::uint64_t Scene::cellKey(std::int64_t cx, std::int64_t cy) {
  return (static_cast<std::uint64_t>(cx) << 32) ^ (static_cast<std::uint64_t>(cy) & 0xFFFFFFFFULL);
}

void Scene::buildIndex() {
  grid_.clear();
  max_static_radius_ = 0.0;
  for (std::uint32_t b = 0; b < bodies_.size(); ++b) {
    const Body& body = bodies_[b];
    if (body.motion >= 0) continue;
    const Vec3 c = body.pose.toWorld(body.sphere_center);
    const auto cx = static_cast<std::int64_t>(std::floor(c.x() / cell_m_));
    const auto cy = static_cast<std::int64_t>(std::floor(c.y() / cell_m_));
    grid_[cellKey(cx, cy)].push_back(b);
    max_static_radius_ = std::max(max_static_radius_, body.sphere_radius);
  }
}

void Scene::staticBodiesNear(const Vec2& xy, double radius, std::vector<std::uint32_t>& out) const {
  out.clear();
  const double r = radius + max_static_radius_;
  const auto x0 = static_cast<std::int64_t>(std::floor((xy.x() - r) / cell_m_));
  const auto x1 = static_cast<std::int64_t>(std::floor((xy.x() + r) / cell_m_));
  const auto y0 = static_cast<std::int64_t>(std::floor((xy.y() - r) / cell_m_));
  const auto y1 = static_cast<std::int64_t>(std::floor((xy.y() + r) / cell_m_));
  for (std::int64_t cy = y0; cy <= y1; ++cy) {
    for (std::int64_t cx = x0; cx <= x1; ++cx) {
      const auto it = grid_.find(cellKey(cx, cy));
      if (it == grid_.end()) continue;
      for (std::uint32_t b : it->second) {
        const Body& body = bodies_[b];
        const Vec3 c = body.pose.toWorld(body.sphere_center);
        if ((c.head<2>() - xy).norm() <= radius + body.sphere_radius) out.push_back(b);
      }
    }
  }
  std::sort(out.begin(), out.end());  // each body sits in one cell: no duplicates
}

BodyPose Scene::pose(std::uint32_t b, double time_s) const {
  const Body& body = bodies_[b];
  if (body.motion < 0) return body.pose;
  const Motion& m = motions_[static_cast<std::size_t>(body.motion)];
  const Lane& lane = m.lane < 0 ? plan_.route.main : plan_.route.side_streets[static_cast<std::size_t>(m.lane)];
  double s;
  if (m.follows_ego) {
    const double ego_s = plan_.routeSAt(time_s);
    s = ego_s + m.gap_m + m.gap_sway_m * std::sin(2.0 * 3.14159265358979323846 * ego_s / m.gap_period_m + m.sway_phase);
  } else {
    const double travelled = m.speed_mps * time_s + m.sway_m * std::sin(m.sway_omega * time_s + m.sway_phase);
    s = m.reverse ? m.s0 - travelled : m.s0 + travelled;
  }
  const Vec2 xy = lane.offsetPoint(s, m.offset_m);
  double yaw = lane.heading(s);
  if (m.reverse) yaw += 3.14159265358979323846;
  BodyPose pose;
  pose.position = Vec3(xy.x(), xy.y(), ground_.height(xy.x(), xy.y()));
  pose.cos_yaw = std::cos(yaw);
  pose.sin_yaw = std::sin(yaw);
  return pose;
}

}  // namespace pcl_pwclo::synth
