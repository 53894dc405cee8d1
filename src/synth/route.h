// The road network of a synthetic sequence: the main road the ego vehicle drives along (its
// centre line) and the side streets that cross it. Each is a polyline with arc length, smooth
// tangents and linear extrapolation beyond its ends (so traffic can drive on and off the map).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace pcl_pwclo::synth {

using Vec2 = Eigen::Vector2d;

class Lane {
 public:
  Lane() = default;
  /// A polyline through `points` (at least two distinct points; repeated points are dropped).
  explicit Lane(const std::vector<Vec2>& points);

  double length() const { return s_.empty() ? 0.0 : s_.back(); }
  const std::vector<Vec2>& points() const { return p_; }
  /// The point at arc length s (extrapolated along the end tangents outside [0, length]).
  Vec2 point(double s) const;
  /// Unit tangent at s, interpolated between the vertex tangents (continuous in s).
  Vec2 tangent(double s) const;
  /// Unit normal to the left of the tangent.
  Vec2 left(double s) const {
    const Vec2 t = tangent(s);
    return {-t.y(), t.x()};
  }
  /// Heading of the tangent, radians.
  double heading(double s) const;
  /// point(s) + offset * left(s).
  Vec2 offsetPoint(double s, double offset) const { return point(s) + offset * left(s); }

 private:
  std::size_t segment(double s) const;

  std::vector<Vec2> p_, tangent_;
  std::vector<double> s_;
};

struct Route {
  Lane main;                       ///< the road the ego vehicle drives along (centre line)
  std::vector<Lane> side_streets;  ///< straight streets crossing it
  std::vector<double> crossing_s;  ///< arc length on `main` of each side street's crossing
  double ego_lane_offset = -1.75;  ///< lateral offset of the ego lane's centre (left positive)
};

}  // namespace pcl_pwclo::synth
