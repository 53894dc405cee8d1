#include "synth/terrain.h"

#include <cmath>

#include "pcl_pwclo/util/random.h"
#include "synth/seeding.h"

namespace pcl_pwclo::synth {
namespace {

// Smoothstep: C1, derivative at most 1.5.
inline double fade(double t) {
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace

Terrain::Terrain(std::uint64_t seed, const TerrainConfig& config) : seed_(seed), config_(config) {
  Rng rng(seed);
  const double grade = rng.uniform(0.0, config.grade_max);
  const double dir = rng.uniform(0.0, 6.283185307179586);
  gx_ = grade * std::cos(dir);
  gy_ = grade * std::sin(dir);
  // Value noise with amplitude A over cells of size c changes by at most 2A across a cell at a
  // rate of at most 1.5 per cell, along each axis: |grad| <= sqrt(2) * 3 A / c.
  slope_bound_ =
      grade + std::sqrt(2.0) * 3.0 *
                  (config.hill_amplitude_m / config.hill_cell_m + config.bump_amplitude_m / config.bump_cell_m);
}

Terrain Terrain::flat() {
  TerrainConfig c;
  c.grade_max = 0.0;
  c.hill_amplitude_m = 0.0;
  c.bump_amplitude_m = 0.0;
  return Terrain(0, c);
}

double Terrain::noise(double x, double y, double cell, std::uint64_t octave) const {
  const double fx = x / cell, fy = y / cell;
  const double ix = std::floor(fx), iy = std::floor(fy);
  const double sx = fade(fx - ix), sy = fade(fy - iy);
  const auto value = [&](double cx, double cy) {
    const auto ux = static_cast<std::uint64_t>(static_cast<std::int64_t>(cx));
    const auto uy = static_cast<std::uint64_t>(static_cast<std::int64_t>(cy));
    const std::uint64_t h = mixBits(seed_ ^ (ux * 0x9E3779B97F4A7C15ULL) ^ (uy * 0xC2B2AE3D27D4EB4FULL) ^ octave);
    return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;  // [-1, 1)
  };
  const double v00 = value(ix, iy), v10 = value(ix + 1, iy);
  const double v01 = value(ix, iy + 1), v11 = value(ix + 1, iy + 1);
  const double a = v00 + sx * (v10 - v00), b = v01 + sx * (v11 - v01);
  return a + sy * (b - a);
}

double Terrain::height(double x, double y) const {
  double h = gx_ * x + gy_ * y;
  if (config_.hill_amplitude_m > 0.0) h += config_.hill_amplitude_m * noise(x, y, config_.hill_cell_m, 1);
  if (config_.bump_amplitude_m > 0.0) h += config_.bump_amplitude_m * noise(x, y, config_.bump_cell_m, 2);
  return h;
}

}  // namespace pcl_pwclo::synth
