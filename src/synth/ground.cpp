#include "synth/ground.h"

#include <algorithm>
#include <cmath>

namespace pcl_pwclo::synth {

Ground::Ground(const Terrain& terrain, const RoadRaster& raster, const GroundConfig& config)
    : terrain_(terrain), raster_(raster), config_(config) {
  // The crown follows the road distance, whose slope is at most ~1.5 after bilinear interpolation.
  slope_bound_ = terrain_.slopeBound() + 1.5 * config_.crown_slope;
}

double Ground::smoothHeight(double x, double y, double road_distance) const {
  return terrain_.height(x, y) - config_.crown_slope * std::min(road_distance, config_.road_half_width_m);
}

double Ground::height(double x, double y) const {
  const double d = raster_.distance(x, y);
  const double curb = d > config_.road_half_width_m ? config_.curb_height_m : 0.0;
  return smoothHeight(x, y, d) + curb;
}

float Ground::reflectivity(double x, double y) const {
  const double d = raster_.distance(x, y);
  if (d <= config_.road_half_width_m) return 0.22f;                       // asphalt
  if (d <= config_.road_half_width_m + config_.sidewalk_m) return 0.32f;  // paving
  return 0.42f;                                                           // grass, gravel
}

bool Ground::intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, double& t_hit) const {
  // The height of the ray above the surface, f(t); the first root is the hit. Secant steps aimed
  // a little beyond the root find a bracket in a few evaluations on this smooth ground (never
  // shorter than the sphere-tracing step f / rate, which cannot cross the surface), then
  // Illinois regula falsi closes it (on a curb's step it closes onto the curb face).
  const double w = config_.road_half_width_m, curb = config_.curb_height_m;
  const auto f = [&](double t) {
    const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
    const double rd = raster_.distance(x, y);
    return o.z() + t * d.z() - smoothHeight(x, y, rd) - (rd > w ? curb : 0.0);
  };
  // Along the ray the height above the smooth surface falls at most this fast per metre; the
  // curb can lower it by `curb` at once, hence the margin in the safe step.
  const double safe_rate = slope_bound_ * std::hypot(d.x(), d.y()) - d.z();
  constexpr double kEps = 1e-3;
  double ta = 0.0, fa = f(0.0);
  if (fa < kEps) return false;
  double tp = -1.0, fp = 0.0;
  for (int iter = 0; iter < 64; ++iter) {
    const double rate = tp >= 0.0 ? (fp - fa) / (ta - tp) : -d.z();
    const double safe = safe_rate > 0.0 ? std::max(fa - curb, 0.0) / safe_rate : 0.0;
    double step = rate > 1e-4 ? 1.05 * fa / rate + 0.01 : 0.0;
    step = std::max(step, safe);
    if (step <= 0.0) {
      if (safe_rate <= 0.0) return false;  // climbs faster than the ground can: never hits
      step = fa / safe_rate;
    }
    const double tb = std::min(ta + step, t_max);
    const double fb = f(tb);
    if (fb < kEps) {
      // Illinois regula falsi on [ta, tb] with f(ta) > 0 > f(tb) (or f(tb) ~ 0).
      double lo = ta, flo = fa, hi = tb, fhi = fb;
      int side = 0;
      for (int k = 0; k < 40 && fhi < -kEps && hi - lo > 1e-4; ++k) {
        const double t = hi - fhi * (hi - lo) / (fhi - flo);
        const double ft = f(t);
        if (ft < kEps) {
          hi = t, fhi = ft;
          if (side == -1) flo *= 0.5;
          side = -1;
        } else {
          lo = t, flo = ft;
          if (side == 1) fhi *= 0.5;
          side = 1;
        }
      }
      t_hit = fhi >= -kEps ? hi : lo;
      return t_hit > 0.0 && t_hit < t_max;
    }
    if (tb >= t_max) return false;
    tp = ta, fp = fa, ta = tb, fa = fb;
  }
  return false;
}

}  // namespace pcl_pwclo::synth
