#include "pcl_pwclo/registration_core.h"

#include <cmath>
#include <filesystem>
#include <optional>
#include <utility>

#include "pcl_pwclo/dataset/ground_plane.h"

#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/geometry.h"
#include "pcl_pwclo/util/model_path.h"
#include "pcl_pwclo/util/shared_cache.h"

namespace pcl_pwclo {

double groundCutForSensorHeight(double height_m) {
  constexpr double kClearanceM = 0.55;  // KITTI: the cut at -1.18 m for the sensor 1.73 m up
  if (!(height_m > 0.0 && height_m <= 10.0))
    throw pcl_pwclo::Error(
        "sensor height " + std::to_string(height_m) +
        " m: give the sensor's height above the road in metres, more than 0 and at most 10 (KITTI: 1.73)");
  return kClearanceM - height_m;
}

void checkMountYaw(double yaw_deg, const std::string& where) {
  if (!(std::abs(yaw_deg) <= 360.0))
    throw pcl_pwclo::Error(where + ": the mount yaw must be in [-360, 360] degrees, got " + std::to_string(yaw_deg));
}

using pcl_pwclo::SE3;

bool warpedStartWanted(const SE3& network, const SE3& guess) {
  if (guess == SE3::Identity()) return false;  // no guess to warp by
  const SE3 d = pcl_pwclo::inverse(guess) * network;
  return d.topRightCorner<3, 1>().norm() > kWarpedStartTranslationM ||
         pcl_pwclo::rotationAngle(d) > kWarpedStartRotationDeg * M_PI / 180.0;
}

struct RegistrationCore::Slot {
  pcl_pwclo::Scan raw;
  bool sampled = false;
  pcl_pwclo::Points samples;                     // preprocessed, in the cloud's own frame
  pcl_pwclo::EncodedCloud encoded;               // pyramid of `samples` (unwarped), when computed
  pcl_pwclo::EncodedCloud encoded_mirrored;      // pyramid of `samples` mirrored (y -> -y), when computed
  std::optional<pcl_pwclo::GroundPlane> ground;  // the road plane of `raw` (ground_alignment), when fitted
};

namespace {

/// Models are loaded once per (file, device) and shared read-only between registration objects.
std::shared_ptr<const pcl_pwclo::PoseEstimator> sharedModel(const std::string& path,
                                                            const pcl_pwclo::EstimatorOptions& o) {
  static pcl_pwclo::SharedCache<std::pair<std::string, std::string>, pcl_pwclo::PoseEstimator> cache;
  std::error_code ec;
  const std::string key_path = std::filesystem::weakly_canonical(path, ec).string();
  return cache.get(std::make_pair(ec ? path : key_path, o.device),
                   [&] { return std::make_shared<const pcl_pwclo::PoseEstimator>(path, o); });
}

bool isIdentity(const SE3& T) {
  return T == SE3::Identity();
}

/// The midpoint of `direct` and `mirrored` brought back (mirrorY): the whole pose, or (kRotation)
/// the rotation only, the translation `direct`'s.
SE3 mirrorMidpoint(const SE3& direct, const SE3& mirrored, MirrorPart part) {
  SE3 mid = pcl_pwclo::interpolatePose(direct, pcl_pwclo::mirrorY(mirrored), 0.5);
  if (part == MirrorPart::kRotation) mid.topRightCorner<3, 1>() = direct.topRightCorner<3, 1>();
  return mid;
}

/// The direct estimate averaged with the mirrored one (RegistrationOptions::mirror_average): the
/// output transform and each level's; the mask and the raw outputs stay the direct run's.
pcl_pwclo::PoseEstimate mirrorAveraged(pcl_pwclo::PoseEstimate direct, const pcl_pwclo::PoseEstimate& mirrored,
                                       MirrorPart part) {
  direct.transform = mirrorMidpoint(direct.transform, mirrored.transform, part);
  for (std::size_t l = 0; l < direct.level_transforms.size(); ++l)
    if (direct.has_level[l])
      direct.level_transforms[l] = mirrorMidpoint(direct.level_transforms[l], mirrored.level_transforms[l], part);
  return direct;
}

}  // namespace

RegistrationCore::RegistrationCore() : source_(std::make_unique<Slot>()), target_(std::make_unique<Slot>()) {}
RegistrationCore::~RegistrationCore() = default;

void RegistrationCore::loadModel() {
  if (model_) return;
  // Before the cache: a cached model would skip the estimator's own setting (setNumThreads(n)
  // then held only for the first object of a model).
  if (options_.threads > 0) pcl_pwclo::setInferenceThreads(options_.threads);
  const std::string path = options_.model_path.empty() ? pcl_pwclo::defaultModelPath() : options_.model_path;
  pcl_pwclo::EstimatorOptions o;
  o.device = options_.device;
  o.threads = options_.threads;
  model_ = sharedModel(path, o);
}

void RegistrationCore::invalidate() {
  model_.reset();
  for (Slot* s : {source_.get(), target_.get()}) {
    s->sampled = false;
    s->encoded = pcl_pwclo::EncodedCloud();
    s->encoded_mirrored = pcl_pwclo::EncodedCloud();
    s->ground.reset();
  }
}

void RegistrationCore::setSource(pcl_pwclo::Scan scan) {
  *source_ = Slot{std::move(scan)};
}
void RegistrationCore::setTarget(pcl_pwclo::Scan scan) {
  *target_ = Slot{std::move(scan)};
}
void RegistrationCore::clearSource() {
  *source_ = Slot{};
}
void RegistrationCore::clearTarget() {
  *target_ = Slot{};
}
void RegistrationCore::swap() {
  std::swap(source_, target_);
}

int RegistrationCore::modelNumPoints() {
  loadModel();
  return model_->numPoints();
}

bool RegistrationCore::levelGroundCutInEffect() {
  loadModel();
  return model_->config().levelGroundCutFor(options_.preprocess.level_ground_cut);
}

void RegistrationCore::sample(Slot& slot, const char* which) {
  if (slot.sampled) return;
  pcl_pwclo::PreprocessOptions p = options_.preprocess;
  const int n = modelNumPoints();
  p.level_ground_cut = levelGroundCutInEffect();
  if (p.num_points == 0) p.num_points = n;
  if (p.num_points != n) {
    throw pcl_pwclo::Error("PWCLORegistration: " + std::to_string(p.num_points) + " points requested, but the model " +
                           "takes N = " + std::to_string(n) +
                           "; use setNumPoints(0) (the model's N) or a model trained for it");
  }
  // The same seed for every cloud: a cloud's sample does not depend on what was registered before.
  pcl_pwclo::Rng rng(options_.seed);
  const std::string what = std::string("PWCLORegistration ") + which;
  if (options_.mount_yaw_deg == 0.0) {
    slot.samples = pcl_pwclo::preprocess(slot.raw, p, rng, what).points;
  } else {  // the crop and the sampling in the travel frame, as in training
    pcl_pwclo::Scan turned = slot.raw;
    const Eigen::Matrix3f R = travelFrame().topLeftCorner<3, 3>().cast<float>();
    turned.leftCols<3>() = (turned.leftCols<3>() * R.transpose()).eval();
    slot.samples = pcl_pwclo::preprocess(turned, p, rng, what).points;
  }
  slot.sampled = true;
}

const pcl_pwclo::EncodedCloud& RegistrationCore::encodedUnwarped(Slot& slot, const char* which, bool mirrored) {
  sample(slot, which);
  pcl_pwclo::EncodedCloud& encoded = mirrored ? slot.encoded_mirrored : slot.encoded;
  if (encoded.empty()) {
    encoded = model_->encode(mirrored ? pcl_pwclo::mirroredY(slot.samples) : slot.samples);
    ++encode_count_;
  }
  return encoded;
}

pcl_pwclo::PoseEstimate RegistrationCore::estimateOnce(const SE3& prewarp, bool mirrored) {
  const pcl_pwclo::EncodedCloud& target = encodedUnwarped(*target_, "target", mirrored);
  if (isIdentity(prewarp)) return model_->estimate(encodedUnwarped(*source_, "source", mirrored), target);
  // Pre-warp the sampled source by the current estimate and encode it (not cached: it depends on
  // the guess). Mirrored: the mirrored source by the mirrored pre-warp.
  pcl_pwclo::Points warped = mirrored ? pcl_pwclo::mirroredY(source_->samples) : source_->samples;
  pcl_pwclo::transformPoints(warped, mirrored ? pcl_pwclo::mirrorY(prewarp) : prewarp);
  ++encode_count_;
  return model_->estimate(model_->encode(warped), target);
}

const pcl_pwclo::Points& RegistrationCore::sourceSamples() {
  sample(*source_, "source");
  return source_->samples;
}

const pcl_pwclo::Points& RegistrationCore::targetSamples() {
  sample(*target_, "target");
  return target_->samples;
}

SE3 RegistrationCore::travelFrame() const {
  if (options_.mount_yaw_deg == 0.0) return SE3::Identity();
  return pcl_pwclo::makeSE3(
      pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3::UnitZ(), options_.mount_yaw_deg * M_PI / 180.0),
      pcl_pwclo::Vec3::Zero());
}

namespace {

/// The network's outputs, computed in the travel frame M, brought back to the sensor frame:
/// T = M^-1 T' M for every transform, M^-1 p for the mask points.
void toSensorFrame(RegistrationCore::Result& r, const SE3& M) {
  const SE3 Mi = pcl_pwclo::inverse(M);
  for (SE3* T : {&r.last_increment, &r.last_prewarp, &r.estimate.transform}) *T = Mi * *T * M;
  for (std::size_t l = 0; l < r.estimate.level_transforms.size(); ++l)
    r.estimate.level_transforms[l] = Mi * r.estimate.level_transforms[l] * M;
  pcl_pwclo::transformPoints(r.estimate.mask_points, Mi);
}

}  // namespace

RegistrationCore::Result RegistrationCore::align(const SE3& guess, int iterations) {
  loadModel();
  if (iterations < 1)
    throw pcl_pwclo::Error("PWCLORegistration: the number of iterations must be at least 1, got " +
                           std::to_string(iterations));
  checkMountYaw(options_.mount_yaw_deg, "PWCLORegistration");
  sample(*target_, "target");
  sample(*source_, "source");
  Result r;
  // The network works in the travel frame M (mount_yaw_deg; the identity by default).
  const SE3 M = travelFrame();
  // A guess whose rotation is off orthonormal (float poses multiplied up by the caller) is made
  // proper first: else the result, R * G, would be refused as improper.
  const SE3 G =
      pcl_pwclo::orthonormalityError(guess.topLeftCorner<3, 3>()) > 1e-9 ? pcl_pwclo::orthonormalize(guess) : guess;
  SE3 current = M * G * pcl_pwclo::inverse(M);
  for (int it = 0; it < iterations; ++it) {
    r.last_prewarp = current;
    r.estimate = estimateOnce(current, false);
    if (options_.mirror_average)
      r.estimate = mirrorAveraged(r.estimate, estimateOnce(current, true), options_.mirror_part);
    r.last_increment = r.estimate.transform;
    current = r.estimate.transform * current;
    r.iterations = it + 1;
  }
  if (options_.mount_yaw_deg != 0.0) {
    toSensorFrame(r, M);
    current = pcl_pwclo::inverse(M) * current * M;
  }
  if (options_.ground_alignment) {
    for (Slot* s : {source_.get(), target_.get()})
      if (!s->ground) s->ground = pcl_pwclo::fitGroundPlane(s->raw, options_.preprocess);
    r.source_ground = *source_->ground;
    r.target_ground = *target_->ground;
    current = pcl_pwclo::alignToGround(current, r.source_ground, r.target_ground);
  }
  r.final_transform = current;
  const auto R = r.final_transform.topLeftCorner<3, 3>();
  r.valid = r.final_transform.allFinite() && pcl_pwclo::orthonormalityError(R) < 1e-6;
  return r;
}

}  // namespace pcl_pwclo
