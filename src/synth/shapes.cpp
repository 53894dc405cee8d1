#include "synth/shapes.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_pwclo::synth {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool intersectBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& o,
                  const Eigen::Vector3d& d, ShapeHit& hit) {
  // Slab test; the entering slab gives the normal.
  double t0 = -kInf, t1 = kInf;
  int axis = -1;
  double sign = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    const double inv = 1.0 / d[a];
    double ta = (lo[a] - o[a]) * inv, tb = (hi[a] - o[a]) * inv;
    double s = -1.0;  // entering through the lo face
    if (ta > tb) {
      std::swap(ta, tb);
      s = 1.0;
    }
    if (ta > t0) {
      t0 = ta;
      axis = a;
      sign = s;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (t0 <= 0.0 || axis < 0) return false;
  hit.t = t0;
  hit.t_exit = t1;
  hit.normal = Eigen::Vector3d::Zero();
  hit.normal[axis] = sign;
  return true;
}

bool intersectCylinder(const Part& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, ShapeHit& hit) {
  const double cx = 0.5 * (p.lo.x() + p.hi.x()), cy = 0.5 * (p.lo.y() + p.hi.y());
  const double r = 0.5 * (p.hi.x() - p.lo.x());
  const double ox = o.x() - cx, oy = o.y() - cy;
  double best = kInf;
  Eigen::Vector3d normal;
  // Side: |(o + t d)_xy|^2 = r^2.
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-12) {
    const double b = ox * d.x() + oy * d.y();
    const double c = ox * ox + oy * oy - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0.0 && c > 0.0) {  // c > 0: the origin is outside the infinite cylinder
      const double t = (-b - std::sqrt(disc)) / a;
      const double z = o.z() + t * d.z();
      if (t > 0.0 && z >= p.lo.z() && z <= p.hi.z()) {
        best = t;
        normal = {(ox + t * d.x()) / r, (oy + t * d.y()) / r, 0.0};
      }
    }
  }
  // Caps.
  if (d.z() != 0.0) {
    for (double zc : {p.lo.z(), p.hi.z()}) {
      const double t = (zc - o.z()) / d.z();
      if (t <= 0.0 || t >= best) continue;
      const double x = ox + t * d.x(), y = oy + t * d.y();
      if (x * x + y * y <= r * r) {
        best = t;
        normal = {0.0, 0.0, zc == p.hi.z() ? 1.0 : -1.0};
      }
    }
  }
  if (best == kInf) return false;
  hit.t = best;
  hit.t_exit = best;
  hit.normal = normal;
  return true;
}

bool intersectEllipsoid(const Part& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, ShapeHit& hit) {
  const Eigen::Vector3d c = 0.5 * (p.lo + p.hi);
  const Eigen::Vector3d inv_r = (0.5 * (p.hi - p.lo)).cwiseInverse();
  const Eigen::Vector3d os = (o - c).cwiseProduct(inv_r), ds = d.cwiseProduct(inv_r);
  const double a = ds.squaredNorm(), b = os.dot(ds), cc = os.squaredNorm() - 1.0;
  if (cc <= 0.0) return false;  // inside
  const double disc = b * b - a * cc;
  if (disc < 0.0) return false;
  const double sq = std::sqrt(disc);
  const double t0 = (-b - sq) / a;
  if (t0 <= 0.0) return false;
  hit.t = t0;
  hit.t_exit = (-b + sq) / a;
  hit.normal = (os + t0 * ds).cwiseProduct(inv_r).normalized();
  return true;
}

}  // namespace

Part Part::box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, float reflectivity, Surface surface) {
  Part p;
  p.kind = ShapeKind::Box;
  p.surface = surface;
  p.reflectivity = reflectivity;
  p.lo = lo.cwiseMin(hi);
  p.hi = lo.cwiseMax(hi);
  return p;
}

Part Part::cylinder(double x, double y, double radius, double z0, double z1, float reflectivity) {
  Part p;
  p.kind = ShapeKind::Cylinder;
  p.reflectivity = reflectivity;
  p.lo = {x - radius, y - radius, std::min(z0, z1)};
  p.hi = {x + radius, y + radius, std::max(z0, z1)};
  return p;
}

Part Part::ellipsoid(const Eigen::Vector3d& center, const Eigen::Vector3d& radii, float reflectivity,
                     float mean_free_path_m, float pass_probability) {
  Part p;
  p.kind = ShapeKind::Ellipsoid;
  p.reflectivity = reflectivity;
  if (mean_free_path_m > 0.0f) {
    p.surface = Surface::Vegetation;
    p.param_a = mean_free_path_m;
    p.param_b = pass_probability;
  }
  p.lo = center - radii.cwiseAbs();
  p.hi = center + radii.cwiseAbs();
  return p;
}

Part quarterTurn(const Part& part, bool ccw) {
  Part turned = part;
  if (ccw) {
    turned.lo = Eigen::Vector3d(-part.hi.y(), part.lo.x(), part.lo.z());
    turned.hi = Eigen::Vector3d(-part.lo.y(), part.hi.x(), part.hi.z());
  } else {
    turned.lo = Eigen::Vector3d(part.lo.y(), -part.hi.x(), part.lo.z());
    turned.hi = Eigen::Vector3d(part.hi.y(), -part.lo.x(), part.hi.z());
  }
  return turned;
}

bool intersect(const Part& part, const Eigen::Vector3d& o, const Eigen::Vector3d& d, ShapeHit& hit) {
  switch (part.kind) {
    case ShapeKind::Box:
      return intersectBox(part.lo, part.hi, o, d, hit);
    case ShapeKind::Cylinder:
      return intersectCylinder(part, o, d, hit);
    case ShapeKind::Ellipsoid:
      return intersectEllipsoid(part, o, d, hit);
  }
  return false;
}

}  // namespace pcl_pwclo::synth
