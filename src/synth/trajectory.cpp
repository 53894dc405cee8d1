#include "synth/trajectory.h"

#include <algorithm>
#include <cmath>

namespace pcl_pwclo::synth {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
}  // namespace

SE3 EgoTrajectory::at(double time_s) const {
  const double f = std::clamp(time_s / period_s_ + 1.0, 0.0, static_cast<double>(world_.size() - 1));
  const auto i = std::min(static_cast<std::size_t>(f), world_.size() - 2);
  const double w = f - static_cast<double>(i);
  return interpolatePose(world_[i], world_[i + 1], w);
}

std::vector<SE3> EgoTrajectory::lidarPoses() const {
  std::vector<SE3> poses;
  const SE3 inv0 = inverse(frame(0));
  poses.push_back(SE3::Identity());
  for (std::size_t i = 1; i < frames(); ++i) poses.push_back(orthonormalize(compose(inv0, frame(i))));
  return poses;
}

Mat3 MountAngles::rotation() const {
  return (Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch_rad, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Vec3::UnitX()))
      .toRotationMatrix();
}

EgoTrajectory placeOnGround(const DrivePlan& plan, const Ground& ground, double sensor_height_m, Rng& rng,
                            const MountAngles& mount_angles, double vibration_rad) {
  const Mat3 mount = mount_angles.rotation();
  // Body motion: pitch from the longitudinal acceleration (nose down when braking) and a slow
  // sway of a few hundredths of a degree.
  const double pitch_per_accel = 0.1 * kDeg;  // per m/s^2
  const double sway_pitch = rng.uniform(0.02, 0.06) * kDeg, sway_roll = rng.uniform(0.02, 0.06) * kDeg;
  const double f_pitch = rng.uniform(1.0, 2.0), f_roll = rng.uniform(0.7, 1.5);
  const double p_pitch = rng.uniform(0.0, 2.0 * kPi), p_roll = rng.uniform(0.0, 2.0 * kPi);
  const double h = 0.8;  // half baseline for the surface slope under the vehicle
  std::vector<SE3> world;
  for (std::size_t i = 0; i < plan.states.size(); ++i) {
    const PlanarState& st = plan.states[i];
    const double time = (static_cast<double>(i) - 1.0) * plan.period_s;
    const Vec2 fwd(std::cos(st.yaw), std::sin(st.yaw)), left(-fwd.y(), fwd.x());
    const Vec2 pf = st.xy + h * fwd, pb = st.xy - h * fwd, pl = st.xy + h * left, pr = st.xy - h * left;
    const double grade_fwd = (ground.height(pf.x(), pf.y()) - ground.height(pb.x(), pb.y())) / (2.0 * h);
    const double grade_left = (ground.height(pl.x(), pl.y()) - ground.height(pr.x(), pr.y())) / (2.0 * h);
    const double accel = std::clamp(st.accel, -6.0, 6.0);
    double pitch =
        -std::atan(grade_fwd) - pitch_per_accel * accel + sway_pitch * std::sin(2.0 * kPi * f_pitch * time + p_pitch);
    double roll = std::atan(grade_left) + sway_roll * std::sin(2.0 * kPi * f_roll * time + p_roll);
    if (vibration_rad > 0.0) {  // road vibration: independent per frame
      pitch += vibration_rad * rng.normal();
      roll += vibration_rad * rng.normal();
    }
    Mat3 R = (Eigen::AngleAxisd(st.yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
              Eigen::AngleAxisd(roll, Vec3::UnitX()))
                 .toRotationMatrix();
    // The sensor turned on its mount (skipped for a level forward mount so that its poses keep
    // their bits: a product with the identity can flip the sign of a zero).
    if (!mount_angles.isLevelForward()) R = R * mount;
    const Vec3 t(st.xy.x(), st.xy.y(), ground.height(st.xy.x(), st.xy.y()) + sensor_height_m);
    world.push_back(makeSE3(R, t));
  }
  return EgoTrajectory(std::move(world), plan.period_s);
}

}  // namespace pcl_pwclo::synth
