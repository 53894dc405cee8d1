// Derived seeds: every random stream of the generator (sensor, route, scene, each frame) is seeded
// from the user's seed and a stream id through a fixed bit mixer, so that any part can be
// regenerated on its own and a seed gives the same bytes on every machine and thread count.
#pragma once

#include <cstdint>

namespace pcl_pwclo::synth {

/// SplitMix64's finaliser: a bijective 64-bit mixer.
inline std::uint64_t mixBits(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// The seed of stream `stream` (and optional index) derived from `seed`.
inline std::uint64_t streamSeed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index = 0) {
  return mixBits(mixBits(mixBits(seed) ^ stream) ^ index);
}

/// Stream ids.
enum Stream : std::uint64_t {
  kSensorStream = 1,
  kRouteStream = 2,
  kTerrainStream = 3,
  kSceneStream = 4,
  kFrameStream = 6,
  kBodyMotionStream = 7
};

}  // namespace pcl_pwclo::synth
