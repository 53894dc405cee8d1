// The options of a synthetic world for the tests: a preset, a number of frames and a seed, with
// the default sensor and traffic (tests change the rest on the copy they get).
#pragma once

#include <cstdint>
#include <string>

#include "synth/world.h"

namespace pcl_pwclo::test_util {

inline pcl_pwclo::synth::WorldOptions worldOptions(const std::string& preset, std::size_t frames, std::uint64_t seed) {
  pcl_pwclo::synth::WorldOptions o;
  o.preset = preset;
  o.frames = frames;
  o.seed = seed;
  return o;
}

}  // namespace pcl_pwclo::test_util
