// pcl_pwclo._pcl_pwclo: the pybind11 bindings behind the Python package pcl_pwclo (docs/python.md).
//
//   Registration     PWCLORegistration<PointXYZ, PointXYZ> with its options as keyword arguments;
//                    register(source, target, guess) and scan-to-scan odometry(scans), as
//                    src/odometry/pwclo_method.cpp and src/odometry/odometry_runner.cpp run it
//   LocalMapOdometry pcl_pwclo::LocalMapOdometry: register_scan(scan) per scan against a local map
//   kitti_metric     pcl_pwclo::evaluateSequence (metrics/evaluation.h) on pose arrays, with the
//                    rotation checks pwclo_eval applies to pose files (metrics/input.h)
//
// Arrays: (N, 3) or (N, 4) float32 / float64 rows x y z [intensity], any strides: each row is read
// once, straight into the PCL cloud the registration takes (a pcl::PointCloud owns its points, so
// that one copy is the least). The GIL is released while the registration runs; each Registration
// holds a mutex, so one shared by several threads registers one pair at a time, always locked
// with the GIL released (no lock-order inversion with the GIL).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <pcl/common/transforms.h>
#include <pcl/search/kdtree.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "pcl_pwclo/local_map_odometry.h"
#include "pcl_pwclo/metrics/evaluation.h"
#include "pcl_pwclo/metrics/input.h"
#include "pcl_pwclo/metrics/kitti_metric.h"
#include "pcl_pwclo/registration.h"
#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/geometry.h"
#include "pcl_pwclo/util/model_path.h"

namespace py = pybind11;

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Reg = pcl_pwclo::PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ>;

std::string shapeText(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s << (d ? ", " : "") << a.shape(d);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

template <typename T>
void readRows(const py::array& a, Cloud& cloud) {
  const auto* base = static_cast<const char*>(a.data());
  const py::ssize_t s0 = a.strides(0), s1 = a.strides(1);
  const std::size_t n = static_cast<std::size_t>(a.shape(0));
  bool dense = true;
  for (std::size_t i = 0; i < n; ++i) {
    const char* row = base + static_cast<py::ssize_t>(i) * s0;
    T v[3];
    for (int c = 0; c < 3; ++c) std::memcpy(&v[c], row + c * s1, sizeof(T));  // any alignment
    pcl::PointXYZ& p = cloud[i];
    p.x = static_cast<float>(v[0]);
    p.y = static_cast<float>(v[1]);
    p.z = static_cast<float>(v[2]);
    dense = dense && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  }
  cloud.is_dense = dense;
}

/// An (N, 3) or (N, 4) float array (x y z [intensity]; the intensity is not used by the network)
/// as a cloud. TypeError for another dtype, ValueError for another shape or no row.
Cloud::Ptr toCloud(const py::handle& obj, const std::string& name) {
  if (obj.is_none()) throw py::type_error(name + ": expected an (N, 3) or (N, 4) float array, got None");
  const py::array a = py::array::ensure(obj);
  if (!a) throw py::type_error(name + ": expected an (N, 3) or (N, 4) float array (x y z [intensity])");
  const py::dtype dt = a.dtype();
  const std::string order = py::str(dt.attr("byteorder"));  // "=" native, "|" n/a, "<" or ">" swapped
  if (dt.kind() != 'f' || (dt.itemsize() != 4 && dt.itemsize() != 8) || (order != "=" && order != "|")) {
    throw py::type_error(name + ": dtype " + std::string(py::str(dt.attr("name"))) +
                         " is not supported; pass float32 or float64 (e.g. points.astype(numpy.float32))");
  }
  if (a.ndim() != 2 || (a.shape(1) != 3 && a.shape(1) != 4)) {
    throw py::value_error(name + ": expected an (N, 3) or (N, 4) array (x y z [intensity]), got shape " + shapeText(a));
  }
  if (a.shape(0) == 0) throw py::value_error(name + ": the array has no point (shape " + shapeText(a) + ")");
  auto cloud = pcl::make_shared<Cloud>();
  cloud->resize(static_cast<std::size_t>(a.shape(0)));  // width N, height 1
  if (dt.itemsize() == 4) {
    readRows<float>(a, *cloud);
  } else {
    readRows<double>(a, *cloud);
  }
  return cloud;
}

/// A 4x4 transform from an array-like (float64, checked finite).
Eigen::Matrix4d toTransform(const py::handle& obj, const std::string& name) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) {
    throw py::value_error(name + ": expected a 4x4 transform" + (a ? ", got shape " + shapeText(a) : std::string()));
  }
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = a.at(r, c);
  if (!T.allFinite()) throw py::value_error(name + ": the transform has a non-finite entry");
  return T;
}

/// Poses as (n, 4, 4), (n, 3, 4) or (n, 12) rows (KITTI's row-major [R|t]).
std::vector<pcl_pwclo::SE3> toPoses(const py::handle& obj, const std::string& name) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw py::type_error(name + ": expected an array of poses");
  const bool rows12 = a.ndim() == 2 && a.shape(1) == 12;
  const bool mats = a.ndim() == 3 && (a.shape(1) == 3 || a.shape(1) == 4) && a.shape(2) == 4;
  if (!rows12 && !mats) {
    throw py::value_error(name + ": expected poses of shape (n, 4, 4), (n, 3, 4) or (n, 12), got " + shapeText(a));
  }
  const std::size_t n = static_cast<std::size_t>(a.shape(0));
  if (n == 0) throw py::value_error(name + ": no pose");
  std::vector<pcl_pwclo::SE3> poses(n, pcl_pwclo::SE3::Identity());
  const double* d = a.data();
  const std::size_t per = rows12 ? 12 : static_cast<std::size_t>(a.shape(1) * 4);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < 12; ++k) poses[i](static_cast<int>(k / 4), static_cast<int>(k % 4)) = d[i * per + k];
  for (std::size_t i = 0; i < n; ++i) {
    if (!poses[i].allFinite()) {
      throw py::value_error(name + ": pose " + std::to_string(i) + " has a non-finite entry");
    }
  }
  return poses;
}

py::array_t<double> posesArray(const std::vector<pcl_pwclo::SE3>& poses) {
  py::array_t<double> out({static_cast<py::ssize_t>(poses.size()), py::ssize_t(4), py::ssize_t(4)});
  auto m = out.mutable_unchecked<3>();
  for (std::size_t i = 0; i < poses.size(); ++i)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(static_cast<py::ssize_t>(i), r, c) = poses[i](r, c);
  return out;
}

using TargetTree = pcl::search::KdTree<pcl::PointXYZ>;

/// PCL's Registration::getFitnessScore(max_range) (pcl/registration/impl/registration.hpp, PCL
/// 1.13): the mean squared distance of the transformed source's points to their nearest target
/// points in `tree` (the target's, built by align()), those farther than max_range left out;
/// DBL_MAX when none is left. Non-finite points are skipped (PCL's search rejects them).
double fitnessScore(const Cloud& source, const TargetTree& tree, const Eigen::Matrix4f& T, double max_range) {
  Cloud moved;
  pcl::transformPointCloud(source, moved, T);
  pcl::Indices index(1);
  std::vector<float> d2(1);
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& p : moved) {
    if (!pcl::isFinite(p)) continue;
    if (tree.nearestKSearch(p, 1, index, d2) > 0 && d2[0] <= max_range) {
      sum += d2[0];
      ++n;
    }
  }
  return n > 0 ? sum / static_cast<double>(n) : std::numeric_limits<double>::max();
}

struct Result {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();
  // the fitness is computed when first read (a nearest search per source point costs several
  // times the registration): the clouds and the float transform PCL's getFitnessScore() uses
  Cloud::ConstPtr source;
  TargetTree::Ptr target_tree;  // the one align() built (pcl::Registration::initCompute), kept
  Eigen::Matrix4f transform_f = Eigen::Matrix4f::Identity();
  std::optional<double> fitness;
  bool converged = false;
  py::array_t<float> mask_points, mask_weights;
  std::array<Eigen::Matrix4d, 4> level_transforms;
  bool ground_aligned = false;
  int refinement_start = -1;
  int refinement_iterations = 0;
};

struct OdometryResult {
  py::array_t<double> poses, relatives;
  py::array_t<bool> converged;
  py::array_t<double> register_ms;
};

class Registration {
 public:
  Registration(const std::optional<std::string>& model_path, int num_points, bool ground_alignment,
               const std::string& refinement, int refinement_iterations, std::uint64_t seed, int threads,
               double minimum_range, const std::string& device, std::optional<double> sensor_height, int max_iterations,
               bool guess_prewarp) {
    setNumPoints(num_points);
    reg_.setGroundAlignment(ground_alignment);
    reg_.setRefinement(pcl_pwclo::parseRefinement(refinement), refinement_iterations);
    reg_.setSeed(seed);
    setThreads(threads);
    reg_.setMinimumRange(minimum_range);
    reg_.setDevice(device);
    if (sensor_height) reg_.setSensorHeight(*sensor_height);
    setMaxIterations(max_iterations);
    reg_.setGuessPrewarp(guess_prewarp);
    // Loaded now (with the device and threads above), as pwclo_method.cpp does: a bad path fails here
    // and the first register() does not pay the load.
    reg_.setModelPath(model_path ? *model_path : pcl_pwclo::defaultModelPath());
  }

  Result registerPair(const py::handle& source, const py::handle& target, const py::handle& guess) {
    Cloud::Ptr src = toCloud(source, "source");
    Cloud::Ptr tgt = toCloud(target, "target");
    Eigen::Matrix4f G = Eigen::Matrix4f::Identity();
    if (!guess.is_none()) G = toTransform(guess, "guess").cast<float>();
    Result r;
    std::vector<float> mask;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      reg_.setInputSource(src);
      reg_.setInputTarget(tgt);
      Cloud aligned;
      // a tree of its own for each pair, so that the result keeps the one align() builds for
      // getFitnessScore() (the next pair's would rebuild a shared one in place)
      auto tree = pcl::make_shared<TargetTree>();
      reg_.setSearchMethodTarget(tree);
      reg_.align(aligned, G);
      r.target_tree = tree;
      r.transform_f = reg_.getFinalTransformation();
      r.transform = r.transform_f.cast<double>();
      r.converged = reg_.hasConverged();
      for (int l = 0; l < 4; ++l) r.level_transforms[l] = reg_.getLevelTransformations()[l].cast<double>();
      r.ground_aligned = reg_.getGroundAligned();
      r.refinement_start = reg_.getRefinementStart();
      r.refinement_iterations = reg_.getRefinementIterations();
      if (const auto m = reg_.getEmbeddingMask()) {
        mask.reserve(m->size() * 4);
        for (const auto& p : *m) mask.insert(mask.end(), {p.x, p.y, p.z, p.intensity});
      }
    }
    const auto M = static_cast<py::ssize_t>(mask.size() / 4);
    r.mask_points = py::array_t<float>({M, py::ssize_t(3)});
    r.mask_weights = py::array_t<float>(M);
    auto pts = r.mask_points.mutable_unchecked<2>();
    auto w = r.mask_weights.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < M; ++i) {
      for (int c = 0; c < 3; ++c) pts(i, c) = mask[static_cast<std::size_t>(4 * i + c)];
      w(i) = mask[static_cast<std::size_t>(4 * i + 3)];
    }
    r.source = src;
    return r;
  }

  OdometryResult odometry(const py::iterable& scans, const std::string& guess) {
    bool constant_velocity;
    if (guess == "auto") {
      constant_velocity = reg_.getRefinementOptions().method != pcl_pwclo::Refinement::kNone;  // pwclo_odometry's
    } else if (guess == "constant-velocity" || guess == "identity") {
      constant_velocity = guess == "constant-velocity";
    } else {
      throw py::value_error("odometry: guess '" + guess + "' is not one of auto, identity, constant-velocity");
    }
    std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
    {
      py::gil_scoped_release release;
      lock.lock();
    }
    std::vector<pcl_pwclo::SE3> poses, relatives;
    std::vector<char> converged;
    std::vector<double> register_ms;
    pcl_pwclo::SE3 last = pcl_pwclo::SE3::Identity();
    for (const py::handle item : scans) {
      const std::size_t j = poses.size();
      Cloud::Ptr cloud = toCloud(item, "scan " + std::to_string(j));
      const pcl_pwclo::SE3 g = constant_velocity ? last : pcl_pwclo::SE3::Identity();
      pcl_pwclo::SE3 T = pcl_pwclo::SE3::Identity();
      bool ok = true;
      double ms = 0.0;
      {
        py::gil_scoped_release release;
        if (j == 0) {
          reg_.setInputTarget(cloud);
        } else {
          const auto t0 = std::chrono::steady_clock::now();
          reg_.setInputSource(cloud);
          Cloud aligned;
          reg_.align(aligned, g.cast<float>());
          ok = reg_.hasConverged();
          T = reg_.getFinalTransformation().cast<double>();
          reg_.swapSourceAndTarget();  // this scan, already encoded, is the next target
          ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
          if (!T.allFinite()) {  // as odometry_runner.cpp: the guess stands
            T = g;
            ok = false;
          }
          T = pcl_pwclo::orthonormalize(T);
        }
      }
      relatives.push_back(T);
      poses.push_back(j == 0 ? pcl_pwclo::SE3::Identity() : pcl_pwclo::SE3(poses.back() * T));
      converged.push_back(ok);
      register_ms.push_back(ms);
      if (j > 0) last = T;
    }
    OdometryResult out;
    out.poses = posesArray(poses);
    out.relatives = posesArray(relatives);
    out.converged = py::array_t<bool>(static_cast<py::ssize_t>(converged.size()));
    out.register_ms = py::array_t<double>(static_cast<py::ssize_t>(register_ms.size()));
    for (std::size_t i = 0; i < converged.size(); ++i) {
      out.converged.mutable_at(static_cast<py::ssize_t>(i)) = converged[i] != 0;
      out.register_ms.mutable_at(static_cast<py::ssize_t>(i)) = register_ms[i];
    }
    return out;
  }

  /// For the overhead benchmark (python/benchmarks/bench_register.py): the milliseconds of each of
  /// `repeats` C++ runs of what register() runs (setInputSource, setInputTarget, align; with
  /// compute_fitness PCL's getFitnessScore() too, what reading RegistrationResult.fitness costs),
  /// timed in C++ on clouds converted once beforehand, and the last getFitnessScore() (NaN without).
  std::pair<std::vector<double>, double> timeAlign(const py::handle& source, const py::handle& target, int repeats,
                                                   bool compute_fitness) {
    Cloud::Ptr src = toCloud(source, "source");
    Cloud::Ptr tgt = toCloud(target, "target");
    std::vector<double> ms;
    double fitness = std::numeric_limits<double>::quiet_NaN();
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    for (int k = 0; k < repeats; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      reg_.setInputSource(src);
      reg_.setInputTarget(tgt);
      Cloud aligned;
      reg_.align(aligned);
      if (compute_fitness) fitness = reg_.getFitnessScore();
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    return {ms, fitness};
  }

  // ---- options (each as PWCLORegistration's setter; changing one under a running register waits) ----
  std::string modelPath() const { return reg_.getModelPath(); }
  void setModelPath(const std::string& p) {
    locked([&] { reg_.setModelPath(p); });
  }
  int numPoints() const { return reg_.getOptions().preprocess.num_points; }
  void setNumPoints(int n) {
    if (n < 0) throw py::value_error("num_points must be >= 0 (0: the model's N), got " + std::to_string(n));
    locked([&] { reg_.setNumPoints(n); });
  }
  bool groundAlignment() const { return reg_.getGroundAlignment(); }
  void setGroundAlignment(bool b) {
    locked([&] { reg_.setGroundAlignment(b); });
  }
  std::string refinement() const { return pcl_pwclo::refinementName(reg_.getRefinementOptions().method); }
  void setRefinement(const std::string& name) {
    const auto r = pcl_pwclo::parseRefinement(name);
    locked([&] { reg_.setRefinement(r, reg_.getRefinementOptions().max_iterations); });
  }
  int refinementIterations() const { return reg_.getRefinementOptions().max_iterations; }
  void setRefinementIterations(int n) {
    locked([&] { reg_.setRefinement(reg_.getRefinementOptions().method, n); });
  }
  std::uint64_t seed() const { return reg_.getOptions().seed; }
  void setSeed(std::uint64_t s) {
    locked([&] { reg_.setSeed(s); });
  }
  int threads() const { return reg_.getOptions().threads; }
  void setThreads(int t) {
    if (t < 0) throw py::value_error("threads must be >= 0 (0: leave libtorch's as is), got " + std::to_string(t));
    locked([&] { reg_.setNumThreads(t); });
  }
  double minimumRange() const { return reg_.getMinimumRange(); }
  void setMinimumRange(double m) {
    locked([&] { reg_.setMinimumRange(m); });
  }
  std::string device() const { return reg_.getDevice(); }
  void setDevice(const std::string& d) {
    locked([&] { reg_.setDevice(d); });
  }
  double groundCut() const { return reg_.getOptions().preprocess.ground_z_m; }
  void setSensorHeight(double h) {
    locked([&] { reg_.setSensorHeight(h); });
  }
  int maxIterations() const { return reg_.getMaximumIterations(); }
  void setMaxIterations(int n) {
    if (n < 1) throw py::value_error("max_iterations must be >= 1, got " + std::to_string(n));
    locked([&] { reg_.setMaximumIterations(n); });
  }
  bool guessPrewarp() const { return reg_.getGuessPrewarp(); }
  void setGuessPrewarp(bool b) {
    locked([&] { reg_.setGuessPrewarp(b); });
  }
  double mountYaw() const { return reg_.getMountYaw(); }
  void setMountYaw(double deg) {
    locked([&] { reg_.setMountYaw(deg); });
  }
  bool guessWarpedStart() const { return reg_.getGuessWarpedStart(); }
  void setGuessWarpedStart(bool b) {
    locked([&] { reg_.setGuessWarpedStart(b); });
  }

  std::string repr() const {
    std::ostringstream s;
    s << "pcl_pwclo.Registration(model_path='" << modelPath() << "', num_points=" << numPoints()
      << ", ground_alignment=" << (groundAlignment() ? "True" : "False") << ", refinement='" << refinement()
      << "', seed=" << seed() << ", threads=" << threads() << ", minimum_range=" << minimumRange() << ", device='"
      << device() << "')";
    return s.str();
  }

 private:
  /// Runs a setter without the GIL (a model load takes a while) once no register() is running.
  template <typename F>
  void locked(F&& f) {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    f();
  }

  mutable Reg reg_;  // PCL's getMaximumIterations() is not const
  std::mutex mutex_;
};

py::dict kittiMetric(const py::handle& gt_obj, const py::handle& result_obj,
                     const std::optional<std::vector<double>>& lengths, std::size_t step,
                     const std::string& precision) {
  pcl_pwclo::MetricOptions options;
  if (lengths) options.lengths_m = *lengths;
  options.step_frames = step;
  if (precision == "double") {
    options.precision = pcl_pwclo::MetricPrecision::kDouble;
  } else if (precision == "devkit-float32") {
    options.precision = pcl_pwclo::MetricPrecision::kDevkitFloat32;
  } else {
    throw py::value_error("precision '" + precision + "' is not one of double, devkit-float32");
  }
  options.validate();
  // As evaluateFolders (metrics/evaluation.h) treats pose files: near rotations orthonormalised,
  // used as given in devkit precision, far ones rejected.
  pcl_pwclo::OrthonormalityPolicy policy;
  policy.orthonormalise = options.precision == pcl_pwclo::MetricPrecision::kDouble;
  std::vector<pcl_pwclo::SE3> gt = pcl_pwclo::checkRotations(toPoses(gt_obj, "gt"), "gt", policy);
  std::vector<pcl_pwclo::SE3> result = pcl_pwclo::checkRotations(toPoses(result_obj, "result"), "result", policy);
  if (gt.size() != result.size()) {
    throw py::value_error("gt has " + std::to_string(gt.size()) + " poses and result " + std::to_string(result.size()) +
                          ": the metric needs one result pose per frame");
  }
  pcl_pwclo::SequenceEvaluation ev;
  {
    py::gil_scoped_release release;
    ev = pcl_pwclo::evaluateSequence("00", gt, result, options);
  }
  py::dict out;
  out["t_rel_pct"] = ev.mean.hasValue() ? ev.mean.t_rel_pct : std::nan("");
  out["r_rel_deg_per_100m"] = ev.mean.hasValue() ? ev.mean.r_rel_deg_per_100m : std::nan("");
  out["records"] = ev.mean.records;
  out["ate_m"] = ev.ate_m;
  out["path_length_m"] = ev.path_length_m;
  out["frames"] = ev.frames;
  py::dict per_length;
  for (std::size_t i = 0; i < options.lengths_m.size() && i < ev.per_length.size(); ++i) {
    const pcl_pwclo::ErrorMean& m = ev.per_length[i];
    per_length[py::float_(options.lengths_m[i])] = py::make_tuple(
        m.hasValue() ? m.t_rel_pct : std::nan(""), m.hasValue() ? m.r_rel_deg_per_100m : std::nan(""), m.records);
  }
  out["per_length"] = per_length;
  return out;
}

}  // namespace

/// pcl_pwclo::LocalMapOdometry with the GIL released while it registers (a mutex per object).
class LocalMap {
 public:
  LocalMap(const std::optional<std::string>& model_path, int threads, double minimum_range, float insert_weight,
           double map_voxel, int map_points_per_voxel, double map_radius, bool deskew, bool adaptive_threshold) {
    auto& net = odometry_.network();
    if (threads > 0) net.setNumThreads(threads);
    net.setMinimumRange(minimum_range);
    net.setModelPath(model_path ? *model_path : pcl_pwclo::defaultModelPath());
    odometry_.setInsertWeight(insert_weight);
    pcl_pwclo::geometric::LocalMapOptions o;
    o.voxel_m = map_voxel;
    o.points_per_voxel = map_points_per_voxel;
    o.radius_m = map_radius;
    odometry_.setMapOptions(o);
    odometry_.setDeskew(deskew);
    odometry_.setAdaptiveThreshold(adaptive_threshold);
  }
  py::array_t<double> registerScan(const py::handle& scan) {
    Cloud::Ptr cloud = toCloud(scan, "scan");
    Eigen::Matrix4d pose;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      pose = odometry_.registerScan(cloud).cast<double>();
    }
    return posesArray({pose}).squeeze();
  }
  py::array_t<double> run(const py::iterable& scans) {
    std::vector<pcl_pwclo::SE3> poses;
    for (const py::handle item : scans) {
      Cloud::Ptr cloud = toCloud(item, "scan " + std::to_string(poses.size()));
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      poses.push_back(odometry_.registerScan(cloud).cast<double>());
    }
    return posesArray(poses);
  }
  py::array_t<double> pose() const { return posesArray({odometry_.getPose().cast<double>()}).squeeze(); }
  py::array_t<double> lastMotion() const { return posesArray({odometry_.getLastMotion().cast<double>()}).squeeze(); }
  bool converged() const { return odometry_.hasConverged(); }
  std::size_t mapSize() const { return odometry_.getMapSize(); }
  py::array_t<float> map() const {
    const auto cloud = odometry_.getMap();
    py::array_t<float> out({static_cast<py::ssize_t>(cloud->size()), py::ssize_t(3)});
    auto m = out.mutable_unchecked<2>();
    for (std::size_t i = 0; i < cloud->size(); ++i)
      for (int c = 0; c < 3; ++c) m(static_cast<py::ssize_t>(i), c) = (*cloud)[i].data[c];
    return out;
  }
  void reset() {
    std::lock_guard<std::mutex> lock(mutex_);
    odometry_.reset();
  }

 private:
  pcl_pwclo::LocalMapOdometry odometry_;
  std::mutex mutex_;
};

namespace {

/// The exception pcl_pwclo::Error as pcl_pwclo.Error (a RuntimeError).
void bindErrors(py::module_& m) {
  py::register_exception<pcl_pwclo::Error>(m, "Error", PyExc_RuntimeError);
}

/// RegistrationResult: what Registration.register() returns.
void bindRegistrationResult(py::module_& m) {
  py::class_<Result>(m, "RegistrationResult", "The result of Registration.register().")
      .def_property_readonly(
          "transform", [](const Result& r) { return Eigen::Matrix4d(r.transform); },
          "4x4 float64: maps the source's points into the target's frame (PCL's getFinalTransformation).")
      .def_property_readonly(
          "fitness",
          [](Result& r) {
            if (!r.fitness) {
              py::gil_scoped_release release;
              r.fitness = fitnessScore(*r.source, *r.target_tree, r.transform_f, std::numeric_limits<double>::max());
            }
            return *r.fitness;
          },
          "PCL's getFitnessScore(): the mean squared distance (m^2) of the aligned source's points to their "
          "nearest target points. Computed when first read (a nearest search per source point, several times "
          "the registration's time), without the GIL.")
      .def(
          "fitness_score",
          [](const Result& r, double max_range) {
            py::gil_scoped_release release;
            return fitnessScore(*r.source, *r.target_tree, r.transform_f, max_range);
          },
          py::arg("max_range") = std::numeric_limits<double>::max(),
          "PCL's getFitnessScore(max_range): pairs farther than max_range (squared distance, m^2, as PCL "
          "compares it) are left out.")
      .def_readonly("converged", &Result::converged, "PCL's hasConverged().")
      .def_readonly("mask_points", &Result::mask_points,
                    "(M, 3) float32: the embedding mask's sampled source points, in the source's frame.")
      .def_readonly("mask_weights", &Result::mask_weights,
                    "(M,) float32: the mask's weight of each point (softmax over points: sums to about 1; higher = "
                    "trusted more).")
      .def_property_readonly(
          "level_transforms",
          [](const Result& r) {
            return std::vector<Eigen::Matrix4d>(r.level_transforms.begin(), r.level_transforms.end());
          },
          "The network's estimate per output level 0 (final) .. 3 (coarse), before the refinement.")
      .def_readonly("ground_aligned", &Result::ground_aligned,
                    "Whether pitch, roll and height were taken from the road (ground_alignment=True and both fits).")
      .def_readonly("refinement_start", &Result::refinement_start,
                    "The start the refinement kept: 0 the network's estimate, 1 the guess, -1 none.")
      .def_readonly("refinement_iterations", &Result::refinement_iterations, "The refinement's iterations.")
      .def("__repr__", [](const Result& r) {
        std::ostringstream s;
        s << "RegistrationResult(converged=" << (r.converged ? "True" : "False") << ", translation=["
          << r.transform(0, 3) << ", " << r.transform(1, 3) << ", " << r.transform(2, 3)
          << "], mask_points=" << r.mask_points.shape(0) << ")";
        return s.str();
      });
}

/// OdometryResult: what Registration.odometry() returns.
void bindOdometryResult(py::module_& m) {
  py::class_<OdometryResult>(m, "OdometryResult", "The result of Registration.odometry().")
      .def_readonly("poses", &OdometryResult::poses,
                    "(n, 4, 4) float64: pose j of each scan in scan 0's frame (poses[0] is the identity).")
      .def_readonly("relatives", &OdometryResult::relatives,
                    "(n, 4, 4) float64: the motion T_j mapping scan j into scan j-1 (relatives[0] is the identity).")
      .def_readonly("converged", &OdometryResult::converged, "(n,) bool: hasConverged() of each pair.")
      .def_readonly("register_ms", &OdometryResult::register_ms, "(n,) float64: the time of each pair's align().");
}

/// Registration's options as properties, set_sensor_height and __repr__.
void bindRegistrationOptions(py::class_<Registration>& cls) {
  cls.def_property("model_path", &Registration::modelPath, &Registration::setModelPath)
      .def_property("num_points", &Registration::numPoints, &Registration::setNumPoints)
      .def_property("ground_alignment", &Registration::groundAlignment, &Registration::setGroundAlignment)
      .def_property("refinement", &Registration::refinement, &Registration::setRefinement)
      .def_property("refinement_iterations", &Registration::refinementIterations,
                    &Registration::setRefinementIterations)
      .def_property("seed", &Registration::seed, &Registration::setSeed)
      .def_property("threads", &Registration::threads, &Registration::setThreads)
      .def_property("minimum_range", &Registration::minimumRange, &Registration::setMinimumRange)
      .def_property("device", &Registration::device, &Registration::setDevice)
      .def_property("max_iterations", &Registration::maxIterations, &Registration::setMaxIterations)
      .def_property("guess_prewarp", &Registration::guessPrewarp, &Registration::setGuessPrewarp)
      .def_property("mount_yaw", &Registration::mountYaw, &Registration::setMountYaw,
                    "The sensor's x axis turned this many degrees about z from the direction of travel (90: x to "
                    "the left, 180: backwards; PWCLORegistration::setMountYaw).")
      .def_property("guess_warped_start", &Registration::guessWarpedStart, &Registration::setGuessWarpedStart,
                    "Where the network's estimate and the guess disagree (0.5 m or 5 deg), also run the network on "
                    "the source warped by the guess, a third start of the refinement (default True; "
                    "PWCLORegistration::setGuessWarpedStart).")
      .def_property_readonly("ground_cut", &Registration::groundCut,
                             "The ground removal's z cut (m, sensor frame); set through sensor_height.")
      .def("set_sensor_height", &Registration::setSensorHeight, py::arg("height_m"),
           "The ground removal for a sensor mounted height_m above the road.")
      .def("__repr__", &Registration::repr);
}

/// Registration: the constructor, register(), odometry() and _time_align(); then its options.
void bindRegistration(py::module_& m) {
  py::class_<Registration> cls(m, "Registration", R"doc(
PWCLO-Net registration (pcl_pwclo::PWCLORegistration), the options as in registration.h.

model_path: a .pwclo model file (None: the shipped default model). Loaded at once.
num_points: points fed to the network per cloud (0: the model's N).
ground_alignment: pitch, roll and height from the fitted road planes.
refinement: "gicp" (default), "vgicp", "point-to-plane", "pcl-gicp" or "none" (the network alone).
refinement_iterations: iterations per refinement pass (>= 1).
seed: the point sampling's seed (the same seed gives the same result).
threads: libtorch intra-op threads, process-wide (0: leave as is).
minimum_range: points nearer the sensor than this (m) are not registered.
device: "cpu", "cuda" or "cuda:N".
sensor_height: the ground removal for a sensor this high (m) above the road (None: KITTI's 1.73 m).
max_iterations: network runs per pair.
guess_prewarp: the guess pre-warps the network's source even with a refinement.
)doc");
  cls.def(py::init<const std::optional<std::string>&, int, bool, const std::string&, int, std::uint64_t, int, double,
                   const std::string&, std::optional<double>, int, bool>(),
          py::kw_only(), py::arg("model_path") = py::none(), py::arg("num_points") = 0,
          py::arg("ground_alignment") = false, py::arg("refinement") = "gicp",
          py::arg("refinement_iterations") = pcl_pwclo::RefinementOptions().max_iterations, py::arg("seed") = 1,
          py::arg("threads") = 0, py::arg("minimum_range") = Reg::kDefaultMinimumRangeM, py::arg("device") = "cpu",
          py::arg("sensor_height") = py::none(), py::arg("max_iterations") = 1, py::arg("guess_prewarp") = false)
      .def("register", &Registration::registerPair, py::arg("source"), py::arg("target"), py::arg("guess") = py::none(),
           R"doc(
Registers source (the new scan) onto target (the previous one).

source, target: (N, 3) or (N, 4) float32 or float64 arrays, rows x y z [intensity] in the sensor
frame (any strides; NaN rows are skipped). guess: an optional 4x4 initial transform.
Returns a RegistrationResult. The GIL is released while it runs. Raises TypeError for another
dtype, ValueError for another shape or an empty array, pcl_pwclo.Error (a RuntimeError) with the
C++ message for a cloud without a usable point or a bad option.
)doc")
      .def("odometry", &Registration::odometry, py::arg("scans"), py::kw_only(), py::arg("guess") = "auto", R"doc(
Scan-to-scan odometry over an iterable of (N, 3) / (N, 4) arrays (each scan encoded once).

guess: "auto" (constant velocity with a refinement, identity without: pwclo_odometry's default),
"identity" or "constant-velocity". Returns an OdometryResult; poses are in scan 0's frame.
)doc")
      .def("_time_align", &Registration::timeAlign, py::arg("source"), py::arg("target"), py::arg("repeats") = 1,
           py::arg("compute_fitness") = true,
           "Milliseconds of each C++ run of what register() runs, timed in C++ (the overhead benchmark).");
  bindRegistrationOptions(cls);
}

/// LocalMapOdometry.
void bindLocalMapOdometry(py::module_& m) {
  py::class_<LocalMap>(m, "LocalMapOdometry", R"doc(
Odometry against a local map (pcl_pwclo::LocalMapOdometry, docs/usage.md): per scan, the network's
estimate and constant velocity are the starts of the mask-weighted GICP against a map of the last
scans; points the mask trusts (weight >= insert_weight) go into the map. No guess is needed.

model_path: a .pwclo model file (None: the shipped model). threads: libtorch threads (0: leave).
minimum_range: nearer points (m) are not registered. map_voxel, map_points_per_voxel, map_radius:
the map's voxel edge (m), points a voxel and radius around the sensor (m). deskew: move each
scan's points to the frame time with the last motion first (uncompensated spinning sweeps).
adaptive_threshold: widen the first pass against the map to 3 sigma of the recent corrections
(LocalMapOdometry::setAdaptiveThreshold; off by default).
)doc")
      .def(py::init<const std::optional<std::string>&, int, double, float, double, int, double, bool, bool>(),
           py::kw_only(), py::arg("model_path") = py::none(), py::arg("threads") = 0,
           py::arg("minimum_range") = Reg::kDefaultMinimumRangeM, py::arg("insert_weight") = 0.5f,
           py::arg("map_voxel") = pcl_pwclo::geometric::LocalMapOptions().voxel_m,
           py::arg("map_points_per_voxel") = pcl_pwclo::geometric::LocalMapOptions().points_per_voxel,
           py::arg("map_radius") = pcl_pwclo::geometric::LocalMapOptions().radius_m, py::arg("deskew") = false,
           py::arg("adaptive_threshold") = false)
      .def("register_scan", &LocalMap::registerScan, py::arg("scan"),
           "Registers the next (N, 3) / (N, 4) scan; returns its 4x4 pose in the first scan's frame.")
      .def("run", &LocalMap::run, py::arg("scans"),
           "register_scan over an iterable of scans; returns the (n, 4, 4) poses.")
      .def_property_readonly("pose", &LocalMap::pose, "The last scan's 4x4 pose.")
      .def_property_readonly("last_motion", &LocalMap::lastMotion,
                             "The last scan's motion into the previous scan's frame (4x4).")
      .def_property_readonly("converged", &LocalMap::converged,
                             "Whether the last registration against the map was valid.")
      .def_property_readonly("map_size", &LocalMap::mapSize, "Points in the map.")
      .def("map", &LocalMap::map, "The map's points, (M, 3) float32, in the first scan's frame.")
      .def("reset", &LocalMap::reset, "Forgets the trajectory and the map.");
}

/// kitti_metric().
void bindMetrics(py::module_& m) {
  m.def("kitti_metric", &kittiMetric, py::arg("gt"), py::arg("result"), py::kw_only(), py::arg("lengths") = py::none(),
        py::arg("step") = 10, py::arg("precision") = "double", R"doc(
The KITTI odometry metric of one sequence, as pwclo_eval computes it (metrics/kitti_metric.h).

gt, result: poses of shape (n, 4, 4), (n, 3, 4) or (n, 12) (KITTI's row-major [R|t] in frame 0's
coordinates), one result per ground-truth pose. lengths: segment lengths in m (None: 100..800);
step: the start-frame step; precision: "double" or "devkit-float32".
Returns a dict: t_rel_pct (%), r_rel_deg_per_100m, records, ate_m, path_length_m, frames and
per_length {L: (t_rel_pct, r_rel_deg_per_100m, records)}. No record gives NaN, never 0.
)doc");
}

/// default_model_path().
void bindModelPath(py::module_& m) {
  m.def("default_model_path", &pcl_pwclo::defaultModelPath,
        "The shipped model's path ($PWCLO_MODEL, the source tree's models/, or the prefix's share/pcl_pwclo/models).");
}

}  // namespace

PYBIND11_MODULE(_pcl_pwclo, m) {
  m.doc() = "PWCLO-Net LiDAR odometry (pcl_pwclo's PWCLORegistration) for NumPy arrays.";
  bindErrors(m);
  bindRegistrationResult(m);  // before Registration, whose register() returns it
  bindOdometryResult(m);      // before Registration, whose odometry() returns it
  bindRegistration(m);
  bindLocalMapOdometry(m);
  bindMetrics(m);
  bindModelPath(m);
}
