#include "synth/objects.h"

#include <algorithm>
#include <cmath>

namespace pcl_pwclo::synth {
namespace {
using V = Eigen::Vector3d;
float reflect(Rng& rng, double lo, double hi) {
  return static_cast<float>(rng.uniform(lo, hi));
}
}  // namespace

std::vector<Part> makeBuilding(double length, double depth, double height, Rng& rng) {
  std::vector<Part> parts;
  const double hl = 0.5 * length;
  Part main = Part::box(V(-hl, 0.0, -1.5), V(hl, depth, height), reflect(rng, 0.3, 0.55), Surface::Windows);
  main.param_a = static_cast<float>(rng.uniform(2.5, 4.0));  // window grid along the facade
  main.param_b = static_cast<float>(rng.uniform(3.0, 3.5));  // storey height
  parts.push_back(main);
  const float trim = reflect(rng, 0.25, 0.6);
  // Pilasters: vertical relief every few window bays.
  if (rng.uniform() < 0.4) {
    const double bay = main.param_a * static_cast<double>(1 + rng.below(2));
    for (double x = -hl + 0.3; x < hl - 0.2; x += bay) {
      parts.push_back(Part::box(V(x - 0.2, -0.3, -0.5), V(x + 0.2, 0.0, height), trim));
    }
  }
  // Balconies and parapets at storey levels.
  const int storeys = std::max(1, static_cast<int>(height / main.param_b));
  const int balconies = static_cast<int>(rng.below(7));
  for (int i = 0; i < balconies && storeys > 1; ++i) {
    const double w = rng.uniform(1.5, 3.5), x = rng.uniform(-hl + w, hl - w);
    const double z = main.param_b * static_cast<double>(1 + rng.below(static_cast<std::uint64_t>(storeys - 1)));
    const double out = rng.uniform(0.8, 1.5);
    parts.push_back(Part::box(V(x - w / 2, -out, z), V(x + w / 2, 0.0, z + rng.uniform(0.15, 1.0)), trim));
  }
  // A cornice or a shop awning.
  if (rng.uniform() < 0.5) parts.push_back(Part::box(V(-hl, -0.4, height - 0.4), V(hl, 0.0, height), trim));
  if (rng.uniform() < 0.3) {
    const double w = std::min(length - 1.0, rng.uniform(3.0, 8.0)), x = rng.uniform(-hl + w / 2, hl - w / 2);
    parts.push_back(Part::box(V(x - w / 2, -1.5, 2.6), V(x + w / 2, 0.0, 2.8), reflect(rng, 0.3, 0.7)));
  }
  return parts;
}

std::vector<Part> makePole(PoleKind kind, Rng& rng) {
  std::vector<Part> parts;
  const float metal = reflect(rng, 0.3, 0.5);
  switch (kind) {
    case PoleKind::Light: {
      const double h = rng.uniform(6.0, 9.0), r = rng.uniform(0.08, 0.15), arm = rng.uniform(1.0, 2.5);
      parts.push_back(Part::cylinder(0.0, 0.0, r, -0.2, h, metal));
      parts.push_back(Part::box(V(-0.05, -arm, h - 0.15), V(0.05, 0.0, h), metal));
      parts.push_back(Part::box(V(-0.2, -arm - 0.2, h - 0.3), V(0.2, -arm + 0.3, h - 0.1), reflect(rng, 0.5, 0.8)));
      break;
    }
    case PoleKind::Sign: {
      const double h = rng.uniform(2.5, 3.5);
      parts.push_back(Part::cylinder(0.0, 0.0, rng.uniform(0.04, 0.08), -0.2, h, metal));
      const double w = rng.uniform(0.3, 0.45);
      parts.push_back(Part::box(V(-w, -0.12, h - 0.8), V(w, -0.08, h), 0.9f, Surface::Retro));
      break;
    }
    case PoleKind::Bollard:
      parts.push_back(Part::cylinder(0.0, 0.0, rng.uniform(0.08, 0.15), -0.2, rng.uniform(0.8, 1.2), metal));
      break;
    case PoleKind::Utility:
      parts.push_back(
          Part::cylinder(0.0, 0.0, rng.uniform(0.12, 0.2), -0.2, rng.uniform(8.0, 10.0), reflect(rng, 0.3, 0.45)));
      break;
  }
  return parts;
}

std::vector<Part> makeStreetFurniture(Rng& rng) {
  const double u = rng.uniform();
  const float refl = reflect(rng, 0.2, 0.6);
  if (u < 0.35) {  // a bench: seat and back
    return {Part::box(V(-0.9, -0.25, 0.0), V(0.9, 0.25, 0.45), refl),
            Part::box(V(-0.9, 0.2, 0.45), V(0.9, 0.3, 0.9), refl)};
  }
  if (u < 0.6) return {Part::cylinder(0.0, 0.0, 0.3, 0.0, 1.0, refl)};  // a litter bin
  if (u < 0.8) {                                                        // a bus shelter: back wall, side panels, roof
    return {Part::box(V(-1.8, 0.6, 0.0), V(1.8, 0.7, 2.4), refl),
            Part::box(V(-1.8, -0.8, 0.2), V(-1.75, 0.6, 2.4), 0.1f, Surface::CarGlass),
            Part::box(V(1.75, -0.8, 0.2), V(1.8, 0.6, 2.4), 0.1f, Surface::CarGlass),
            Part::box(V(-1.9, -0.9, 2.4), V(1.9, 0.8, 2.55), refl)};
  }
  return {Part::box(V(-0.8, -0.5, 0.0), V(0.8, 0.5, 0.7), refl)};  // a planter
}

std::vector<Part> makeTree(Rng& rng) {
  std::vector<Part> parts;
  const double trunk_h = rng.uniform(2.0, 4.0), trunk_r = rng.uniform(0.1, 0.3);
  const double rxy = rng.uniform(1.5, 3.5), rz = rng.uniform(1.2, 3.0);
  parts.push_back(Part::cylinder(0.0, 0.0, trunk_r, -0.2, trunk_h + 0.5 * rz, reflect(rng, 0.3, 0.45)));
  parts.push_back(Part::ellipsoid(V(0.0, 0.0, trunk_h + 0.8 * rz), V(rxy, rxy * rng.uniform(0.85, 1.15), rz),
                                  reflect(rng, 0.35, 0.55), static_cast<float>(rng.uniform(0.5, 1.5)),
                                  static_cast<float>(rng.uniform(0.05, 0.25))));
  return parts;
}

std::vector<Part> makeBush(Rng& rng, double length) {
  std::vector<Part> parts;
  const float refl = reflect(rng, 0.35, 0.55);
  const double rz = rng.uniform(0.5, 1.0);
  if (length <= 0.0) {
    const double r = rng.uniform(0.6, 1.5), bush_rz = rz * rng.uniform(1.0, 1.3);
    parts.push_back(Part::ellipsoid(V(0.0, 0.0, 0.6 * bush_rz), V(r, r, bush_rz), refl,
                                    static_cast<float>(rng.uniform(0.3, 0.6)), 0.05f));
    return parts;
  }
  const double r = rng.uniform(0.6, 1.0), hedge_rz = rng.uniform(0.7, 1.3);
  for (double x = -0.5 * length + r; x <= 0.5 * length - r + 1e-9; x += 1.2 * r) {
    parts.push_back(Part::ellipsoid(V(x, 0.0, 0.6 * hedge_rz), V(r, r * 0.8, hedge_rz), refl, 0.4f, 0.05f));
  }
  if (parts.empty()) parts.push_back(Part::ellipsoid(V(0.0, 0.0, 0.6 * rz), V(r, r, rz), refl, 0.4f, 0.05f));
  return parts;
}

std::vector<Part> makeWall(double length, double height, double thickness, float reflectivity) {
  return {Part::box(V(-0.5 * length, -0.5 * thickness, -0.5), V(0.5 * length, 0.5 * thickness, height), reflectivity)};
}

std::vector<Part> makeFence(double length, double height) {
  std::vector<Part> parts;
  const int posts = std::max(2, static_cast<int>(std::ceil(length / 2.5)) + 1);
  for (int i = 0; i < posts; ++i) {
    const double x = -0.5 * length + length * i / (posts - 1);
    parts.push_back(Part::box(V(x - 0.05, -0.05, -0.3), V(x + 0.05, 0.05, height), 0.35f));
  }
  for (double z : {0.35 * height, 0.85 * height}) {
    parts.push_back(Part::box(V(-0.5 * length, -0.03, z), V(0.5 * length, 0.03, z + 0.1), 0.35f));
  }
  return parts;
}

std::vector<Part> makeGuardRail(double length) {
  std::vector<Part> parts;
  parts.push_back(Part::box(V(-0.5 * length, -0.05, 0.5), V(0.5 * length, 0.05, 0.85), 0.55f));
  for (double x = -0.5 * length + 0.5; x < 0.5 * length; x += 2.0) {
    parts.push_back(Part::box(V(x - 0.05, 0.05, -0.3), V(x + 0.05, 0.15, 0.75), 0.4f));
  }
  return parts;
}

std::vector<Part> makeCar(Rng& rng, double* length_out) {
  std::vector<Part> parts;
  const double u = rng.uniform();
  const float paint = u < 0.4 ? reflect(rng, 0.05, 0.15) : u < 0.8 ? reflect(rng, 0.2, 0.4) : reflect(rng, 0.5, 0.7);
  const bool van = rng.uniform() < 0.15;
  const double length = van ? rng.uniform(5.0, 5.6) : rng.uniform(4.2, 4.8);
  const double width = van ? rng.uniform(1.9, 2.05) : rng.uniform(1.7, 1.9);
  const double hl = 0.5 * length, hw = 0.5 * width;
  if (van) {
    parts.push_back(Part::box(V(-hl, -hw, 0.3), V(hl, hw, rng.uniform(1.9, 2.3)), paint));
    parts.push_back(Part::box(V(hl - 0.05, -hw + 0.1, 1.1), V(hl + 0.01, hw - 0.1, 1.8), 0.1f, Surface::CarGlass));
  } else {
    const double body_top = rng.uniform(1.0, 1.2);
    parts.push_back(Part::box(V(-hl, -hw, 0.3), V(hl, hw, body_top), paint));
    const double cabin = rng.uniform(2.2, 2.6), cw = 0.5 * rng.uniform(1.5, 1.7), shift = rng.uniform(-0.5, -0.1);
    parts.push_back(Part::box(V(shift - 0.5 * cabin, -cw, body_top),
                              V(shift + 0.5 * cabin, cw, body_top + rng.uniform(0.4, 0.55)), 0.1f, Surface::CarGlass));
  }
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      const double x = sx * (hl - 0.85), y = sy * (hw - 0.15);
      parts.push_back(Part::box(V(x - 0.33, y - 0.12, 0.0), V(x + 0.33, y + 0.12, 0.66), 0.05f));
    }
    // Licence plates are retro-reflective.
    parts.push_back(Part::box(V(sx * hl - 0.01, -0.26, 0.4), V(sx * hl + sx * 0.02, 0.26, 0.52), 0.9f, Surface::Retro));
  }
  if (length_out) *length_out = length;
  return parts;
}

std::vector<Part> makeCyclist(Rng& rng) {
  const float cloth = reflect(rng, 0.15, 0.5);
  return {Part::box(V(-0.85, -0.05, 0.0), V(0.85, 0.05, 1.0), 0.25f),  // bike
          Part::box(V(-0.1, -0.15, 0.35), V(0.3, 0.15, 1.0), cloth),   // legs
          Part::box(V(-0.3, -0.2, 1.0), V(0.15, 0.2, 1.65), cloth),    // torso
          Part::box(V(-0.1, -0.1, 1.65), V(0.12, 0.1, 1.9), 0.3f)};    // head
}

std::vector<Part> makePedestrian(Rng& rng) {
  const double h = rng.uniform(1.55, 1.95), w = 0.5 * rng.uniform(0.4, 0.5);  // height, half shoulder width
  const float trousers = reflect(rng, 0.08, 0.4), top = reflect(rng, 0.1, 0.6);
  const double hip = 0.5 * h, neck = 0.82 * h;
  std::vector<Part> parts = {
      Part::box(V(-0.08, -0.7 * w, 0.0), V(0.08, -0.1 * w, hip), trousers),  // legs
      Part::box(V(-0.08, 0.1 * w, 0.0), V(0.08, 0.7 * w, hip), trousers),
      Part::box(V(-0.12, -w, hip), V(0.12, w, neck), top),                                     // torso and arms
      Part::ellipsoid(V(0.0, 0.0, 0.5 * (neck + h)), V(0.09, 0.08, 0.5 * (h - neck)), 0.3f)};  // head
  if (rng.uniform() < 0.3)
    parts.push_back(Part::box(V(-0.15, w, 0.45 * h), V(0.15, w + 0.12, 0.7 * h), reflect(rng, 0.1, 0.5)));
  return parts;
}

std::vector<Part> makePillar(double side, double height, float reflectivity) {
  return {Part::box(V(-0.5 * side, -0.5 * side, -0.5), V(0.5 * side, 0.5 * side, height), reflectivity)};
}

std::vector<Part> makeGantry(double half_width, Rng& rng) {
  std::vector<Part> parts;
  const float metal = reflect(rng, 0.35, 0.5);
  for (double y : {-half_width, half_width}) parts.push_back(Part::cylinder(0.0, y, 0.25, -0.2, 6.6, metal));
  parts.push_back(Part::box(V(-0.3, -half_width, 6.0), V(0.3, half_width, 6.6), metal));
  const int signs = 1 + static_cast<int>(rng.below(3));
  for (int i = 0; i < signs; ++i) {
    const double w = rng.uniform(2.0, 4.0), c = rng.uniform(-half_width + w, half_width - w);
    parts.push_back(
        Part::box(V(-0.35, c - w / 2, 6.6), V(-0.3, c + w / 2, rng.uniform(8.0, 9.0)), 0.9f, Surface::Retro));
  }
  return parts;
}

}  // namespace pcl_pwclo::synth
