// The scenery of each environment along one side (+1 left, -1 right) of a road (docs/spec/synthetic-lidar.md
// §3.2-§3.4), one file each: env_urban.cpp, env_country.cpp, env_highway.cpp, env_corridor.cpp, env_parking.cpp.
#pragma once

#include "pcl_pwclo/util/random.h"
#include "synth/preset.h"

namespace pcl_pwclo::synth::detail {

class Placer;

void placeUrbanSide(Placer& placer, const Preset& p, int side, Rng& rng);
void placeCountrySide(Placer& placer, const Preset& p, int side, Rng& rng);
void placeHighwaySide(Placer& placer, const Preset& p, int side, Rng& rng);
/// Draws nothing: the corridor is the same on every seed.
void placeCorridorSide(Placer& placer, const Preset& p, int side);
void placeParkingSide(Placer& placer, const Preset& p, int side, Rng& rng);

}  // namespace pcl_pwclo::synth::detail
