// The Placer and fillOpenGround (docs/spec/synthetic-lidar.md §3.1-§3.2; synth/placer.h).
#include "synth/placer.h"

#include <algorithm>
#include <cmath>

#include "synth/objects.h"

namespace pcl_pwclo::synth::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

bool Placer::place(const std::vector<Part>& parts, double s, int side, double distance, double half_length, double y0,
                   double y1, double min_road, bool check_occupancy) {
  const Vec2 origin = lane_.offsetPoint(s, side * distance);
  const double yaw = lane_.heading(s) + (side > 0 ? 0.0 : kPi);
  const Vec2 away(-std::sin(yaw), std::cos(yaw));
  Footprint fp;
  fp.center = origin + 0.5 * (y0 + y1) * away;
  fp.yaw = yaw;
  fp.half_length = half_length;
  fp.half_width = 0.5 * (y1 - y0);
  if (min_road > 0.0 && raster_.minDistance(fp) < min_road) return false;
  // Bodies may touch (a row of houses, the segments of a fence): the occupancy test leaves out
  // a rim of about one raster cell.
  Footprint core = fp;
  core.half_length = std::max(0.1, fp.half_length - 0.3);
  core.half_width = std::max(0.1, fp.half_width - 0.3);
  if (check_occupancy && !raster_.isFree(core)) return false;
  if (check_occupancy) raster_.occupy(core);
  scene_.addStatic(parts, origin, yaw, scene_.ground().height(origin.x(), origin.y()));
  return true;
}

void fillOpenGround(Placer& placer, int side, double d0, double d1, double density, double min_road, Rng& rng) {
  const double L = placer.lane().length();
  for (double s = rng.uniform(0.0, 4.0); s < L; s += rng.uniform(4.0, 8.0)) {
    for (double d = d0 + rng.uniform(0.0, 3.0); d < d1; d += rng.uniform(4.0, 8.0)) {
      if (rng.uniform() >= density) continue;
      const double u = rng.uniform();
      if (u < 0.45) {
        placer.place(makeTree(rng), s, side, d, 0.4, -0.4, 0.4, min_road);
      } else if (u < 0.8) {
        placer.place(makeBush(rng), s, side, d, 1.0, -1.0, 1.0, min_road);
      } else {
        const double len = rng.uniform(2.5, 6.0), depth = rng.uniform(2.0, 4.0);
        placer.place(makeWall(len, rng.uniform(2.2, 3.5), depth, static_cast<float>(rng.uniform(0.25, 0.6))), s, side,
                     d + 0.5 * depth, 0.5 * len, -0.5 * depth, 0.5 * depth, min_road);
      }
    }
  }
}

}  // namespace pcl_pwclo::synth::detail
