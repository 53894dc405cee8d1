// The dispatcher: the scenery of the preset's environment along every road, then the traffic
// (docs/spec/synthetic-lidar.md §3.1-§3.4; synth/environments.h, synth/traffic.h).
#include "synth/scene_builder.h"

#include <vector>

#include "synth/environments.h"
#include "synth/placer.h"
#include "synth/traffic.h"

namespace pcl_pwclo::synth {

void populateScene(Scene& scene, RoadRaster& raster, const Preset& preset, const SceneOptions& options, Rng& rng) {
  // The main road first, then the side streets (which get what still fits).
  std::vector<const Lane*> lanes{&scene.plan().route.main};
  for (const Lane& street : scene.plan().route.side_streets) lanes.push_back(&street);
  for (const Lane* lane : lanes) {
    detail::Placer placer(scene, raster, *lane);
    for (int side : {1, -1}) {
      Rng side_rng = rng.split();
      switch (preset.environment) {
        case Environment::Urban:
          detail::placeUrbanSide(placer, preset, side, side_rng);
          break;
        case Environment::Country:
          detail::placeCountrySide(placer, preset, side, side_rng);
          break;
        case Environment::Highway:
          detail::placeHighwaySide(placer, preset, side, side_rng);
          break;
        case Environment::Corridor:
          detail::placeCorridorSide(placer, preset, side);
          break;
        case Environment::Parking:
          detail::placeParkingSide(placer, preset, side, side_rng);
          break;
      }
    }
  }
  if (options.moving_objects) {
    Rng traffic = rng.split();
    detail::addTraffic(scene, preset, options.traffic_scale, traffic);
  }
  scene.buildIndex();
}

}  // namespace pcl_pwclo::synth
