// PoseEstimator: the PWCLO-Net inference core behind a pointer (docs/design.md, "Libraries").
#include "pcl_pwclo/nn/pose_estimator.h"

#include <atomic>
#include <limits>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "nn/interop.h"
#include "nn/pwclo_net.h"
#include "nn/weights_io.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {

void tuneAllocatorForInference() {
#if defined(__GLIBC__)
  static const bool done = [] {
    mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);  // glibc's maximum on 64-bit
    mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
    mallopt(M_TOP_PAD, 64 * 1024 * 1024);
    return true;
  }();
  (void)done;
#endif
}

int inferenceThreads() {
  return torch::get_num_threads();
}

void setInferenceThreads(int threads) {
  if (threads < 1) throw Error("setInferenceThreads: need at least 1 thread, got " + std::to_string(threads));
  if (torch::get_num_threads() != threads) torch::set_num_threads(threads);
}

struct EncodedCloud::Data {
  nn::Pyramid pyramid;
  Points points;
  std::uint64_t owner = 0;
};

const Points& EncodedCloud::points() const {
  if (!data_) throw Error("EncodedCloud::points: the cloud is empty (use PoseEstimator::encode)");
  return data_->points;
}

struct PoseEstimator::Impl {
  nn::PwcloNet net{nullptr};
  torch::Device device{torch::kCPU};
  std::uint64_t id = 0;
};

namespace {

std::uint64_t nextId() {
  static std::atomic<std::uint64_t> n{1};
  return n++;
}

std::unique_ptr<PoseEstimator::Impl> makeImpl(nn::PwcloNet net, const EstimatorOptions& o) {
  if (o.threads > 0) setInferenceThreads(o.threads);
  if (o.tune_allocator) tuneAllocatorForInference();
  auto impl = std::make_unique<PoseEstimator::Impl>();
  impl->device = nn::parseDevice(o.device);
  impl->net = std::move(net);
  impl->net->to(impl->device);
  impl->net->eval();
  impl->id = nextId();
  return impl;
}

}  // namespace

PoseEstimator::PoseEstimator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

PoseEstimator::PoseEstimator(const std::string& model_path, const EstimatorOptions& options)
    : impl_(makeImpl(nn::loadWeights(model_path), options)) {}

PoseEstimator PoseEstimator::randomInit(const nn::ModelConfig& config, const EstimatorOptions& options) {
  torch::manual_seed(options.seed);
  return PoseEstimator(makeImpl(nn::PwcloNet(config), options));
}

PoseEstimator PoseEstimator::withNumPoints(int num_points, const EstimatorOptions& options) const {
  EstimatorOptions o = options;
  o.device = device();
  auto cpu = nn::withNumPoints(impl_->net, num_points);
  return PoseEstimator(makeImpl(std::move(cpu), o));
}

PoseEstimator::~PoseEstimator() = default;
PoseEstimator::PoseEstimator(PoseEstimator&&) noexcept = default;
PoseEstimator& PoseEstimator::operator=(PoseEstimator&&) noexcept = default;

EncodedCloud PoseEstimator::encode(const Points& pts) const {
  const int n = numPoints();
  if (pts.rows() != n)
    throw Error("PoseEstimator::encode: got " + std::to_string(pts.rows()) + " points, the model takes exactly " +
                std::to_string(n) + "; sample the scan to N = " + std::to_string(n) + " first (preprocess.h)");
  if (!pts.allFinite()) throw Error("PoseEstimator::encode: the points contain NaN or Inf; drop them before sampling");
  auto data = std::make_shared<EncodedCloud::Data>();
  data->points = pts;
  data->owner = impl_->id;
  torch::NoGradGuard ng;
  const auto xyz = torch::from_blob(const_cast<float*>(pts.data()), {1, n, 3}, torch::kFloat).clone().to(impl_->device);
  data->pyramid = impl_->net->encode(xyz);
  EncodedCloud e;
  e.data_ = std::move(data);
  return e;
}

PoseEstimate PoseEstimator::estimate(const EncodedCloud& source, const EncodedCloud& target) const {
  if (source.empty() || target.empty()) throw Error("PoseEstimator::estimate: an input cloud is empty (use encode)");
  if (source.data_->owner != impl_->id || target.data_->owner != impl_->id)
    throw Error("PoseEstimator::estimate: a cloud was encoded by another PoseEstimator; encode it with this one");
  torch::NoGradGuard ng;
  const auto out = impl_->net->forward(source.data_->pyramid, target.data_->pyramid);
  PoseEstimate e;
  for (int l = 0; l < 4; ++l) {
    if (!out.levels[l].q.defined()) continue;
    e.has_level[l] = true;
    // A degenerate or overflowing input (coordinates of 1e30 with the crop opened) can make the
    // output non-finite or the quaternion zero: a NaN transform, which the callers report as not
    // converged, instead of quatNormalize's exception (test_registration_hostile.cpp).
    const auto& q = out.levels[l].q;
    const bool usable = torch::isfinite(q).all().item<bool>() && torch::isfinite(out.levels[l].t).all().item<bool>() &&
                        q.norm().item<double>() > 0.0;
    e.level_transforms[l] =
        usable ? nn::poseFromTensors(q, out.levels[l].t) : SE3::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  const int f = out.finest();
  e.transform = e.level_transforms[f];
  const auto q = out.q().to(torch::kCPU, torch::kDouble), t = out.t().to(torch::kCPU, torch::kDouble);
  e.q = Quat(q[0][0].item<double>(), q[0][1].item<double>(), q[0][2].item<double>(), q[0][3].item<double>());
  e.t = Vec3(t[0][0].item<double>(), t[0][1].item<double>(), t[0][2].item<double>());
  const auto& lvl = out.levels[f];
  const auto xyz = lvl.xyz[0].to(torch::kCPU, torch::kFloat).contiguous();
  const int64_t m = xyz.size(0);
  e.mask_points.resize(m, 3);
  std::memcpy(e.mask_points.data(), xyz.data_ptr<float>(), sizeof(float) * 3 * m);
  torch::Tensor w = lvl.mask.defined() ? torch::softmax(lvl.mask[0], 0).mean(1) : torch::full({m}, 1.0 / m);
  w = w.to(torch::kCPU, torch::kFloat).contiguous();
  e.mask_weights = Eigen::Map<const Eigen::VectorXf>(w.data_ptr<float>(), m);
  return e;
}

PoseEstimate PoseEstimator::estimate(const Points& source, const Points& target) const {
  return estimate(encode(source), encode(target));
}

int PoseEstimator::numPoints() const {
  return impl_->net->config.num_points;
}
const nn::ModelConfig& PoseEstimator::config() const {
  return impl_->net->config;
}
std::string PoseEstimator::device() const {
  return impl_->device.str();
}
std::int64_t PoseEstimator::numParameters() const {
  return impl_->net->numParameters();
}
std::vector<std::pair<std::string, std::int64_t>> PoseEstimator::parameterCounts() const {
  return impl_->net->parameterCounts();
}
void PoseEstimator::save(const std::string& path) const {
  nn::saveWeights(impl_->net, path);
}

}  // namespace pcl_pwclo
