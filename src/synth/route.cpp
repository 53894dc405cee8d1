#include "synth/route.h"

#include <algorithm>
#include <cmath>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::synth {

Lane::Lane(const std::vector<Vec2>& points) {
  for (const auto& q : points) {
    if (p_.empty() || (q - p_.back()).norm() > 1e-6) p_.push_back(q);
  }
  if (p_.size() < 2) throw Error("route: a lane needs at least two distinct points");
  s_.resize(p_.size());
  s_[0] = 0.0;
  for (std::size_t i = 1; i < p_.size(); ++i) s_[i] = s_[i - 1] + (p_[i] - p_[i - 1]).norm();
  tangent_.resize(p_.size());
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == p_.size() ? i : i + 1;
    tangent_[i] = (p_[b] - p_[a]).normalized();
  }
}

std::size_t Lane::segment(double s) const {
  if (s <= 0.0) return 0;
  if (s >= s_.back()) return s_.size() - 2;
  const auto it = std::upper_bound(s_.begin(), s_.end(), s);
  return static_cast<std::size_t>(it - s_.begin()) - 1;
}

Vec2 Lane::point(double s) const {
  if (s <= 0.0) return p_.front() + s * tangent_.front();
  if (s >= s_.back()) return p_.back() + (s - s_.back()) * tangent_.back();
  const std::size_t i = segment(s);
  const double f = (s - s_[i]) / (s_[i + 1] - s_[i]);
  return p_[i] + f * (p_[i + 1] - p_[i]);
}

Vec2 Lane::tangent(double s) const {
  if (s <= 0.0) return tangent_.front();
  if (s >= s_.back()) return tangent_.back();
  const std::size_t i = segment(s);
  const double f = (s - s_[i]) / (s_[i + 1] - s_[i]);
  const Vec2 t = (1.0 - f) * tangent_[i] + f * tangent_[i + 1];
  const double n = t.norm();
  return n > 1e-9 ? Vec2(t / n) : Vec2((p_[i + 1] - p_[i]).normalized());
}

double Lane::heading(double s) const {
  const Vec2 t = tangent(s);
  return std::atan2(t.y(), t.x());
}

}  // namespace pcl_pwclo::synth
