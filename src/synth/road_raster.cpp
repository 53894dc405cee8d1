#include "synth/road_raster.h"

#include <algorithm>
#include <cmath>

namespace pcl_pwclo::synth {
namespace {

std::int64_t floorDiv(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

double segmentDistance(const Vec2& q, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  double f = len2 > 0.0 ? (q - a).dot(ab) / len2 : 0.0;
  f = std::clamp(f, 0.0, 1.0);
  return (q - (a + f * ab)).norm();
}

}  // namespace

RoadRaster::RoadRaster(double cell_m, double reach_m) : cell_(cell_m), reach_(reach_m) {}

std::uint64_t RoadRaster::key(std::int64_t tx, std::int64_t ty) {
  return (static_cast<std::uint64_t>(tx) << 32) ^ (static_cast<std::uint64_t>(ty) & 0xFFFFFFFFULL);
}

const RoadRaster::Tile* RoadRaster::findTile(std::int64_t tx, std::int64_t ty) const {
  const auto it = tiles_.find(key(tx, ty));
  return it == tiles_.end() ? nullptr : it->second.get();
}

RoadRaster::Tile& RoadRaster::tile(std::int64_t tx, std::int64_t ty) {
  auto& slot = tiles_[key(tx, ty)];
  if (!slot) {
    slot = std::make_unique<Tile>();
    std::fill(std::begin(slot->distance), std::end(slot->distance), static_cast<float>(reach_));
    std::fill(std::begin(slot->occupied), std::end(slot->occupied), std::uint8_t{0});
  }
  return *slot;
}

float RoadRaster::cellDistance(std::int64_t ix, std::int64_t iy) const {
  const std::int64_t tx = floorDiv(ix, kTile), ty = floorDiv(iy, kTile);
  const Tile* t = findTile(tx, ty);
  if (!t) return static_cast<float>(reach_);
  return t->distance[(iy - ty * kTile) * kTile + (ix - tx * kTile)];
}

void RoadRaster::addLane(const Lane& lane) {
  // Chords of about 2 m: on a 10 m radius the chord lies within 5 cm of the arc.
  const double step = 2.0;
  const int n = std::max(1, static_cast<int>(std::ceil(lane.length() / step)));
  for (int k = 0; k < n; ++k) {
    const Vec2 a = lane.point(lane.length() * k / n), b = lane.point(lane.length() * (k + 1) / n);
    const Vec2 lo = a.cwiseMin(b).array() - reach_, hi = a.cwiseMax(b).array() + reach_;
    const auto ix0 = static_cast<std::int64_t>(std::floor(lo.x() / cell_));
    const auto ix1 = static_cast<std::int64_t>(std::floor(hi.x() / cell_));
    const auto iy0 = static_cast<std::int64_t>(std::floor(lo.y() / cell_));
    const auto iy1 = static_cast<std::int64_t>(std::floor(hi.y() / cell_));
    for (std::int64_t iy = iy0; iy <= iy1; ++iy) {
      const std::int64_t ty = floorDiv(iy, kTile);
      for (std::int64_t ix = ix0; ix <= ix1; ++ix) {
        const Vec2 q((ix + 0.5) * cell_, (iy + 0.5) * cell_);
        const double d = segmentDistance(q, a, b);
        if (d >= reach_) continue;
        const std::int64_t tx = floorDiv(ix, kTile);
        float& cell = tile(tx, ty).distance[(iy - ty * kTile) * kTile + (ix - tx * kTile)];
        cell = std::min(cell, static_cast<float>(d));
      }
    }
  }
}

double RoadRaster::distance(double x, double y) const {
  const double fx = x / cell_ - 0.5, fy = y / cell_ - 0.5;
  const double flx = std::floor(fx), fly = std::floor(fy);
  const auto ix = static_cast<std::int64_t>(flx), iy = static_cast<std::int64_t>(fly);
  const double sx = fx - flx, sy = fy - fly;
  float d00, d10, d01, d11;
  const std::int64_t tx = floorDiv(ix, kTile), ty = floorDiv(iy, kTile);
  const std::int64_t lx = ix - tx * kTile, ly = iy - ty * kTile;
  if (lx < kTile - 1 && ly < kTile - 1) {  // all four cells in one tile: one lookup
    const Tile* t = findTile(tx, ty);
    if (!t) return reach_;
    const float* c = t->distance + ly * kTile + lx;
    d00 = c[0], d10 = c[1], d01 = c[kTile], d11 = c[kTile + 1];
  } else {
    d00 = cellDistance(ix, iy), d10 = cellDistance(ix + 1, iy);
    d01 = cellDistance(ix, iy + 1), d11 = cellDistance(ix + 1, iy + 1);
  }
  const double a = d00 + sx * (d10 - d00), b = d01 + sx * (d11 - d01);
  return a + sy * (b - a);
}

template <typename F>
void RoadRaster::forEachCell(const Footprint& f, F&& visit) const {
  const double c = std::cos(f.yaw), s = std::sin(f.yaw);
  const int nu = std::max(1, static_cast<int>(std::ceil(2.0 * f.half_length / cell_)));
  const int nv = std::max(1, static_cast<int>(std::ceil(2.0 * f.half_width / cell_)));
  for (int i = 0; i <= nu; ++i) {
    const double u = -f.half_length + 2.0 * f.half_length * i / nu;
    for (int j = 0; j <= nv; ++j) {
      const double v = -f.half_width + 2.0 * f.half_width * j / nv;
      const double x = f.center.x() + c * u - s * v, y = f.center.y() + s * u + c * v;
      if (!visit(x, static_cast<std::int64_t>(std::floor(x / cell_)), y,
                 static_cast<std::int64_t>(std::floor(y / cell_)))) {
        return;
      }
    }
  }
}

double RoadRaster::minDistance(const Footprint& f) const {
  double best = reach_;
  forEachCell(f, [&](double x, std::int64_t, double y, std::int64_t) {
    best = std::min(best, distance(x, y));
    return true;
  });
  return best;
}

bool RoadRaster::isFree(const Footprint& f) const {
  bool free = true;
  forEachCell(f, [&](double, std::int64_t ix, double, std::int64_t iy) {
    const std::int64_t tx = floorDiv(ix, kTile), ty = floorDiv(iy, kTile);
    const Tile* t = findTile(tx, ty);
    if (t && t->occupied[(iy - ty * kTile) * kTile + (ix - tx * kTile)]) free = false;
    return free;
  });
  return free;
}

void RoadRaster::occupy(const Footprint& f) {
  forEachCell(f, [&](double, std::int64_t ix, double, std::int64_t iy) {
    const std::int64_t tx = floorDiv(ix, kTile), ty = floorDiv(iy, kTile);
    tile(tx, ty).occupied[(iy - ty * kTile) * kTile + (ix - tx * kTile)] = 1;
    return true;
  });
}

}  // namespace pcl_pwclo::synth
