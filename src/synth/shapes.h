// The primitives a synthetic scene is built from, each given by its axis-aligned bounds in the
// frame of the body it belongs to (x forward, y left, z up from the ground): a box filling the
// bounds, a vertical cylinder or an ellipsoid inscribed in them. Analytic ray intersection.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace pcl_pwclo::synth {

enum class ShapeKind : std::uint8_t { Box, Cylinder, Ellipsoid };

/// How a surface answers a laser ray.
enum class Surface : std::uint8_t {
  Solid,      ///< diffuse return with the part's reflectivity
  Windows,    ///< facade with a grid of glass windows: no return, or one from the room behind
  CarGlass,   ///< often no return
  Retro,      ///< retro-reflective (signs, plates): bright at any incidence
  Vegetation  ///< a stochastic volume: returns at a random depth or lets the ray through
};

struct Part {
  ShapeKind kind = ShapeKind::Box;
  Surface surface = Surface::Solid;
  float reflectivity = 0.4f;
  /// Vegetation: mean free path (m) and the chance that a ray crosses without a return.
  /// Windows: the window grid period along the facade and in height (m).
  float param_a = 0.0f, param_b = 0.0f;
  Eigen::Vector3d lo, hi;  ///< bounds in the body frame

  static Part box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, float reflectivity,
                  Surface surface = Surface::Solid);
  /// A vertical cylinder with its axis at (x, y), from z0 to z1.
  static Part cylinder(double x, double y, double radius, double z0, double z1, float reflectivity);
  /// An ellipsoid; vegetation when `mean_free_path_m` > 0.
  static Part ellipsoid(const Eigen::Vector3d& center, const Eigen::Vector3d& radii, float reflectivity,
                        float mean_free_path_m = 0.0f, float pass_probability = 0.0f);
};

/// The part turned a quarter turn about the body's z axis, counter-clockwise seen from above when
/// `ccw` ((x, y) -> (-y, x)), else clockwise ((x, y) -> (y, -x)); its bounds stay axis-aligned.
Part quarterTurn(const Part& part, bool ccw);

/// A ray's first hit of a part: distance along the (unit) ray and the surface normal.
struct ShapeHit {
  double t = 0.0;          ///< entry distance
  double t_exit = 0.0;     ///< exit distance (for volumes)
  Eigen::Vector3d normal;  ///< outward unit normal at the entry point, body frame
};

/// The first intersection of the ray o + t d (d unit, body frame) with the part's surface at
/// t > 0. A ray starting inside a box or an ellipsoid does not hit it. Returns false on a miss.
bool intersect(const Part& part, const Eigen::Vector3d& o, const Eigen::Vector3d& d, ShapeHit& hit);

}  // namespace pcl_pwclo::synth
