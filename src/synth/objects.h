// The things a synthetic street is made of, as parts in their own body frame (x along the
// object, y to its left, z up from the ground at the origin; docs/spec/synthetic-lidar.md
// §3.2-§3.4). Dimensions are drawn from `rng` within realistic ranges.
#pragma once

#include <vector>

#include "pcl_pwclo/util/random.h"
#include "synth/shapes.h"

namespace pcl_pwclo::synth {

/// A building whose facade is the plane y = 0 (the street at y < 0), x in [-length/2, length/2],
/// extending to y = depth; glass windows, balconies, pilasters and a cornice on the facade.
std::vector<Part> makeBuilding(double length, double depth, double height, Rng& rng);
/// A pole at the origin: "light" (with an arm over the street at -y), "sign" or "bollard".
enum class PoleKind { Light, Sign, Bollard, Utility };
std::vector<Part> makePole(PoleKind kind, Rng& rng);
/// Street furniture on a sidewalk: a bench, a litter bin, a bus shelter or a planter.
std::vector<Part> makeStreetFurniture(Rng& rng);
/// A tree: trunk and a crown that is a stochastic volume (foliage).
std::vector<Part> makeTree(Rng& rng);
/// A bush or, with `length` > 0, a hedge of that length along x.
std::vector<Part> makeBush(Rng& rng, double length = 0.0);
/// A wall along x (centred), `height` high.
std::vector<Part> makeWall(double length, double height, double thickness, float reflectivity);
/// A fence along x (centred): posts and two rails.
std::vector<Part> makeFence(double length, double height);
/// A guard rail along x (centred): posts and a rail at 0.5-0.85 m.
std::vector<Part> makeGuardRail(double length);
/// A car or van, facing +x, centred; returns its length in `length`.
std::vector<Part> makeCar(Rng& rng, double* length = nullptr);
/// A cyclist on a bike facing +x.
std::vector<Part> makeCyclist(Rng& rng);
/// A pedestrian facing +x, 1.55-1.95 m tall: legs, torso with arms, head; sometimes a bag.
std::vector<Part> makePedestrian(Rng& rng);
/// A square pillar (a parking deck's column), `side` wide, from below the ground to `height`.
std::vector<Part> makePillar(double side, double height, float reflectivity);
/// A sign gantry across a road of half width `half_width` (uprights at y = +-half_width).
std::vector<Part> makeGantry(double half_width, Rng& rng);

}  // namespace pcl_pwclo::synth
