// The non-templated inference core of PWCLORegistration: per-cloud caches (sampled points and
// their encoded pyramids), the guess contract and the iterations. No PCL and no torch here: the
// template in registration.h only converts PCL clouds into scans and forwards.
#pragma once

#include <memory>
#include <string>

#include "pcl_pwclo/dataset/ground_plane.h"
#include "pcl_pwclo/dataset/preprocess.h"
#include "pcl_pwclo/dataset/scan.h"
#include "pcl_pwclo/nn/pose_estimator.h"

namespace pcl_pwclo {

/// What mirror averaging averages (RegistrationOptions::mirror_part).
enum class MirrorPart {
  kPose,      ///< the midpoint of the two poses: rotation (slerp) and translation (mean)
  kRotation,  ///< the rotation's midpoint; the translation the direct run's
};

/// Options of the registration, with the paper's defaults.
struct RegistrationOptions {
  std::string model_path;                   ///< empty: the shipped default model (pcl_pwclo::defaultModelPath)
  std::string device = "cpu";               ///< "cpu", "cuda", "cuda:N"
  int threads = 0;                          ///< > 0: libtorch intra-op threads (process-wide); 0: leave as is
  std::uint64_t seed = 1;                   ///< sampling seed: the same seed gives the same result
  pcl_pwclo::PreprocessOptions preprocess;  ///< crop, ground removal, N (0 = the model's N)
  /// Not in the paper: also run the network on the pair mirrored across the sensor's x-z plane
  /// (y -> -y) and take the midpoint of the two estimates (pcl_pwclo::interpolatePose at 1/2), which cancels the
  /// part of the network's error that is not mirror-symmetric (docs/network.md, "Mirror
  /// averaging"); twice the network's time.
  bool mirror_average = false;
  /// With mirror_average: the whole pose, or the rotation only (the mirrored run misjudges a
  /// highway's speed, docs/model-card.md, "Mirror-averaged rotation").
  MirrorPart mirror_part = MirrorPart::kPose;
  /// Not in the paper: pitch, roll and height from the road planes fitted to the two clouds
  /// (pcl_pwclo::alignToGround; docs/network.md, "Pitch, roll and height from the road"), applied to
  /// the final transform; the network's yaw and translation along the road kept.
  bool ground_alignment = false;
  /// Not in the paper: the guess-warped start (warpedStartWanted; PWCLORegistration::setGuessWarpedStart,
  /// LocalMapOdometry): where the network's estimate and the guess disagree, the network also
  /// registers the source warped by the guess, its answer another start of the refinement.
  bool guess_warped_start = true;
  /// Not in the paper: the sensor's mount yaw in degrees, its x axis turned this much about z
  /// (counter-clockwise seen from above) from the direction of travel (pwclo_synth --mount-yaw's
  /// convention: 90 = x to the left, 180 = backwards). The network sees both clouds turned by it
  /// into the travel frame it was trained in (x forward) and its estimate is turned back:
  /// T = Rz(-yaw) T' Rz(yaw) (docs/design.md, "Sensors mounted sideways or backwards"). In [-360, 360].
  double mount_yaw_deg = 0.0;
};

/// The ground-removal cut (PreprocessOptions::ground_z_m) for a sensor mounted `height_m` above
/// the road: 0.55 - height_m, i.e. drop what lies less than 0.55 m above the road, as the default
/// -1.18 m does for KITTI's HDL-64E at 1.73 m. Throws pcl_pwclo::Error unless 0 < height_m <= 10.
double groundCutForSensorHeight(double height_m);

/// Throws pcl_pwclo::Error naming `where` and the value unless |yaw_deg| <= 360
/// (RegistrationOptions::mount_yaw_deg).
void checkMountYaw(double yaw_deg, const std::string& where);

/// The guess-warped start (PWCLORegistration::setGuessWarpedStart, LocalMapOdometry): the network's
/// estimate on the raw pair and the guess disagree, so that the network also runs on the source
/// warped by the guess (as the paper's warp-refinement warps the source by the coarser estimate,
/// Sec. 3.5), when they are farther apart than kWarpedStartTranslationM or kWarpedStartRotationDeg.
/// At 10 Hz the network and constant velocity agree well within these and the second run is
/// skipped; keyframes metres apart, beyond the motions the network was trained on, are where they
/// part (docs/design.md, "The guess-warped start").
constexpr double kWarpedStartTranslationM = 0.5;
constexpr double kWarpedStartRotationDeg = 5.0;
/// True when `guess` is not the identity (no guess) and the two are farther apart than that.
bool warpedStartWanted(const pcl_pwclo::SE3& network, const pcl_pwclo::SE3& guess);

class RegistrationCore {
 public:
  RegistrationCore();
  ~RegistrationCore();

  RegistrationOptions& options() { return options_; }
  const RegistrationOptions& options() const { return options_; }
  /// Loads (or fetches from the process-wide cache) the model of options().model_path; throws
  /// pcl_pwclo::Error naming the path when it is missing or corrupt. Called lazily by align().
  void loadModel();
  /// The loaded model (null before loadModel()). Cores with the same model file (however the path
  /// is spelt) and device hold the same object: one load per process, shared read-only.
  const std::shared_ptr<const pcl_pwclo::PoseEstimator>& model() const { return model_; }
  /// Drops the model and every cache (after changing the model, device or preprocessing options).
  void invalidate();

  void setSource(pcl_pwclo::Scan scan);
  void setTarget(pcl_pwclo::Scan scan);
  void clearSource();
  void clearTarget();
  /// Exchanges source and target with their caches (scan-to-scan odometry encodes each scan once).
  void swap();

  struct Result {
    pcl_pwclo::SE3 final_transform;  ///< R_k ... R_1 G: maps the raw source into the target
    pcl_pwclo::SE3 last_increment;   ///< R_k
    int iterations = 0;
    bool valid = false;                ///< finite, proper rotation
    pcl_pwclo::PoseEstimate estimate;  ///< the last network output
    pcl_pwclo::SE3 last_prewarp;       ///< the transform applied to the source before the last run
    /// ground_alignment: the two road fits (unfitted without the option).
    pcl_pwclo::GroundPlane source_ground, target_ground;
    /// Whether the ground alignment was applied: both road planes fitted; false without the option
    /// or when a fit was refused (the network's pitch, roll and height then stand).
    bool groundAligned() const { return source_ground.fitted && target_ground.fitted; }
  };
  /// Runs the network `iterations` times, each on the source re-warped by the current estimate,
  /// starting from `guess` (docs/design.md, "Frames and conventions": the guess pre-warps the
  /// source; final = R * G).
  Result align(const pcl_pwclo::SE3& guess, int iterations);
  /// The turn into the travel frame (RegistrationOptions::mount_yaw_deg): Rz(yaw); identity at 0.
  pcl_pwclo::SE3 travelFrame() const;

  /// Sampled points of the source and target (in their own frame, turned into the travel frame when
  /// options().mount_yaw_deg is set), for tests.
  const pcl_pwclo::Points& sourceSamples();
  const pcl_pwclo::Points& targetSamples();
  /// How many times a cloud was encoded since construction (tests check the caches with it).
  std::size_t encodeCount() const { return encode_count_; }
  int modelNumPoints();
  /// Whether the clouds are cut level with their road (options().preprocess.level_ground_cut, or
  /// recorded in the model: a model trained with the cut is always run with it). Loads the model.
  bool levelGroundCutInEffect();

 private:
  struct Slot;
  void sample(Slot& slot, const char* which);
  const pcl_pwclo::EncodedCloud& encodedUnwarped(Slot& slot, const char* which, bool mirrored);
  /// One network run on the source pre-warped by `prewarp` (mirrored: both clouds mirrored, the
  /// pre-warp too; the estimate is returned in the mirrored frame).
  pcl_pwclo::PoseEstimate estimateOnce(const pcl_pwclo::SE3& prewarp, bool mirrored);

  RegistrationOptions options_;
  std::shared_ptr<const pcl_pwclo::PoseEstimator> model_;
  std::unique_ptr<Slot> source_, target_;
  std::size_t encode_count_ = 0;
};

}  // namespace pcl_pwclo
