// A synthetic scene: rigid bodies made of primitive parts, either static (buildings, poles,
// trees, parked cars...) or moving along a lane of the route with their own speed profile (cars,
// cyclists). Static bodies are indexed in a 2D grid for the per-frame range query.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "pcl_pwclo/dataset/labels.h"
#include "pcl_pwclo/util/geometry.h"
#include "synth/drive_plan.h"
#include "synth/ground.h"
#include "synth/shapes.h"

namespace pcl_pwclo::synth {

/// How a moving body travels along a lane: arc length s(t) with lateral offset (left positive).
struct Motion {
  int lane = -1;  ///< -1: the main road; k >= 0: side street k
  double offset_m = 0.0;
  bool reverse = false;  ///< drives against the lane's direction
  /// s(t) = s0 +- (speed t + sway sin(omega t + phase)); the speed varies by sway * omega.
  double s0 = 0.0, speed_mps = 0.0, sway_m = 0.0, sway_omega = 0.0, sway_phase = 0.0;
  /// A lead car: s(t) = ego s(t) + gap + gap_sway sin(2 pi ego_s / gap_period + phase), so that it
  /// keeps its distance while the ego vehicle stands.
  bool follows_ego = false;
  double gap_m = 0.0, gap_sway_m = 0.0, gap_period_m = 100.0;
};

/// Where a body stands at some time: world position of its origin and heading.
struct BodyPose {
  Vec3 position = Vec3::Zero();
  double cos_yaw = 1.0, sin_yaw = 0.0;
  Vec3 toBody(const Vec3& p) const {
    const Vec3 q = p - position;
    return {cos_yaw * q.x() + sin_yaw * q.y(), -sin_yaw * q.x() + cos_yaw * q.y(), q.z()};
  }
  Vec3 directionToBody(const Vec3& d) const {
    return {cos_yaw * d.x() + sin_yaw * d.y(), -sin_yaw * d.x() + cos_yaw * d.y(), d.z()};
  }
  Vec3 toWorld(const Vec3& p) const {
    return {position.x() + cos_yaw * p.x() - sin_yaw * p.y(), position.y() + sin_yaw * p.x() + cos_yaw * p.y(),
            position.z() + p.z()};
  }
};

struct Body {
  std::uint32_t first_part = 0, part_count = 0;
  BodyPose pose;                      ///< static bodies
  Vec3 sphere_center = Vec3::Zero();  ///< bounding sphere in the body frame
  double sphere_radius = 0.0;
  std::uint32_t label = kLabelStatic;
  int motion = -1;  ///< index into motions(), -1 when static
};

class Scene {
 public:
  /// The plan and ground must outlive the scene (moving bodies are posed from them).
  Scene(const DrivePlan& plan, const Ground& ground) : plan_(plan), ground_(ground) {}

  /// Adds a static body whose origin stands on the ground at xy with heading yaw.
  std::uint32_t addStatic(const std::vector<Part>& parts, const Vec2& xy, double yaw, double base_z);
  /// Adds a moving body; its label is kLabelMovingFirst + the count of moving bodies before it.
  std::uint32_t addMoving(const std::vector<Part>& parts, const Motion& motion);
  /// Builds the grid index of static bodies (call once after adding them).
  void buildIndex();

  const std::vector<Body>& bodies() const { return bodies_; }
  const std::vector<Part>& parts() const { return parts_; }
  const std::vector<Motion>& motions() const { return motions_; }
  const std::vector<std::uint32_t>& movingBodies() const { return moving_; }
  const Ground& ground() const { return ground_; }
  const DrivePlan& plan() const { return plan_; }

  /// The pose of body b at a time (static bodies ignore the time).
  BodyPose pose(std::uint32_t b, double time_s) const;
  /// Static bodies whose bounding sphere may reach within `radius` of xy, sorted, unique.
  void staticBodiesNear(const Vec2& xy, double radius, std::vector<std::uint32_t>& out) const;

 private:
  std::uint32_t add(const std::vector<Part>& parts, Body body);
  static std::uint64_t cellKey(std::int64_t cx, std::int64_t cy);

  const DrivePlan& plan_;
  const Ground& ground_;
  std::vector<Body> bodies_;
  std::vector<Part> parts_;
  std::vector<Motion> motions_;
  std::vector<std::uint32_t> moving_;
  double cell_m_ = 20.0;
  double max_static_radius_ = 0.0;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid_;
};

}  // namespace pcl_pwclo::synth
