#include "pcl_pwclo/odometry/pwclo_method.h"

#include <chrono>
#include <sstream>

#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/registration.h"
#include "pcl_pwclo/util/model_path.h"

namespace pcl_pwclo {
namespace {

using Clock = std::chrono::steady_clock;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

class PwcloOdometry : public OdometryMethod {
 public:
  PwcloOdometry(const RegistrationOptions& o, int iterations, const RefinementOptions& refinement)
      : options_(o), iterations_(iterations) {
    configureNetwork(reg_, o);
    reg_.setMirrorAveraging(o.mirror_average, o.mirror_part);
    reg_.setGroundAlignment(o.ground_alignment);
    reg_.setMaximumIterations(iterations);
    reg_.setRefinementOptions(refinement);
  }

  std::string name() const override { return "pwclo"; }
  std::string parameters() const override {
    std::ostringstream s;
    const auto& o = reg_.getOptions();
    s << "PWCLO-Net, model " << o.model_path << ", device " << o.device << ", N = model's, crop |x|,|y| < "
      << o.preprocess.crop_x_m << " m, ground z < " << o.preprocess.ground_z_m << " m removed, " << iterations_
      << " run(s) per pair, seed " << o.seed;
    if (o.mount_yaw_deg != 0.0) s << ", mount yaw " << o.mount_yaw_deg << " deg (the network in the travel frame)";
    if (reg_.getLevelGroundCut()) {
      s << ", level ground cut (parallel to the fitted road plane"
        << (o.preprocess.level_ground_cut ? ")" : "; the model was trained with it)");
    }
    if (o.ground_alignment) s << ", pitch, roll and height from the fitted road planes";
    if (o.mirror_average) {
      s << ", mirror averaging (the pair and its mirror image, midpoint"
        << (o.mirror_part == MirrorPart::kRotation ? " of the rotation; the direct translation)" : ")");
    }
    const RefinementOptions& r = reg_.getRefinementOptions();
    if (r.method != Refinement::kNone) {
      s << ", refinement " << refinementName(r.method) << " (mask-weighted, at most " << r.max_iterations
        << " iterations, voxel " << r.voxel_m << " m, max correspondence " << r.max_correspondence_m << " m)";
    }
    return s.str();
  }
  int threads() const override { return options_.threads; }
  std::string runSummary() const override {
    if (!options_.ground_alignment) return {};
    return "ground_aligned_pairs " + std::to_string(aligned_pairs_) + "\nground_not_aligned_pairs " +
           std::to_string(not_aligned_pairs_) + "\n";
  }
  std::string runWarning() const override {
    if (not_aligned_pairs_ == 0) return {};
    return "the ground alignment found no road plane in " + std::to_string(not_aligned_pairs_) + " of " +
           std::to_string(aligned_pairs_ + not_aligned_pairs_) + " pairs (fewer than " +
           std::to_string(pcl_pwclo::kGroundMinInliers) +
           " points near a plane under the ground cut, or a tilt above " +
           std::to_string(int(pcl_pwclo::kGroundMaxTiltDeg)) +
           " deg); their pitch, roll and height are the network's. Check --sensor-height (the ground cut) "
           "for this sensor, or leave out --ground-alignment where there is no road";
  }
  void reset() override { has_previous_ = false; }

  pcl_pwclo::SE3 next(const pcl_pwclo::Scan& scan, const pcl_pwclo::SE3& guess, FrameTiming& timing,
                      bool& converged) override {
    auto t0 = Clock::now();
    Cloud::Ptr cloud = toCloudXYZ(scan);
    timing.preprocess_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    timing.register_ms = 0.0;
    converged = true;
    if (!has_previous_) {
      reg_.setInputTarget(cloud);
      has_previous_ = true;
      return pcl_pwclo::SE3::Identity();
    }
    t0 = Clock::now();
    reg_.setInputSource(cloud);
    Cloud aligned;
    reg_.align(aligned, guess.cast<float>());
    converged = reg_.hasConverged();
    if (options_.ground_alignment) ++(reg_.getGroundAligned() ? aligned_pairs_ : not_aligned_pairs_);
    const pcl_pwclo::SE3 T = reg_.getFinalTransformation().cast<double>();
    reg_.swapSourceAndTarget();  // this scan, already encoded, is the next target
    timing.register_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return T;
  }

 private:
  RegistrationOptions options_;
  int iterations_;
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg_;
  bool has_previous_ = false;
  std::size_t aligned_pairs_ = 0, not_aligned_pairs_ = 0;  // with the ground alignment
};

}  // namespace

void configureNetwork(PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ>& reg, const RegistrationOptions& o) {
  reg.setModelPath(o.model_path.empty() ? pcl_pwclo::defaultModelPath() : o.model_path);
  reg.setDevice(o.device);
  reg.setNumThreads(o.threads);
  reg.setSeed(o.seed);
  reg.setCrop(o.preprocess.crop_x_m, o.preprocess.crop_y_m);
  reg.setGroundRemoval(o.preprocess.remove_ground, o.preprocess.ground_z_m);
  reg.setLevelGroundCut(o.preprocess.level_ground_cut);
  reg.setNumPoints(o.preprocess.num_points);
  reg.setGuessWarpedStart(o.guess_warped_start);
  reg.setMountYaw(o.mount_yaw_deg);
  reg.setModelPath(reg.getModelPath());  // load now (with the device and threads above)
}

std::unique_ptr<OdometryMethod> makePwcloMethod(const RegistrationOptions& options, int iterations,
                                                const RefinementOptions& refinement) {
  return std::make_unique<PwcloOdometry>(options, iterations, refinement);
}

}  // namespace pcl_pwclo
