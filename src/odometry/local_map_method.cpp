#include "pcl_pwclo/odometry/local_map_method.h"

#include <chrono>
#include <sstream>

#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/local_map_odometry.h"
#include "pcl_pwclo/odometry/pwclo_method.h"

namespace pcl_pwclo {
namespace {

using Clock = std::chrono::steady_clock;

class LocalMapMethod : public OdometryMethod {
 public:
  LocalMapMethod(const RegistrationOptions& o, const RefinementOptions& refinement, const LocalMapSettings& settings)
      : threads_(o.threads) {
    configureNetwork(odometry_.network(), o);
    odometry_.setRefinementOptions(refinement);
    odometry_.setMapOptions(settings.map);
    odometry_.setInsertWeight(settings.insert_weight);
    odometry_.setDeskew(settings.deskew);
    odometry_.setAdaptiveThreshold(settings.adaptive_threshold);
  }

  std::string name() const override { return "pwclo-map"; }
  std::string parameters() const override {
    const RefinementOptions& r = odometry_.getRefinementOptions();
    const pcl_pwclo::geometric::LocalMapOptions& m = odometry_.getMapOptions();
    std::ostringstream s;
    s << "PWCLO-Net (model " << odometry_.network().getModelPath() << ") against a local map: refinement "
      << refinementName(r.method) << " (mask-weighted, voxel " << r.voxel_m << " m, max correspondence "
      << r.max_correspondence_m << " m), map voxel " << m.voxel_m << " m, " << m.points_per_voxel
      << " points a voxel, radius " << m.radius_m << " m, insertion weight " << odometry_.getInsertWeight()
      << (odometry_.getDeskew() ? ", deskewed" : "")
      << (odometry_.getAdaptiveThreshold() ? ", adaptive first-pass threshold" : "");
    return s.str();
  }
  int threads() const override { return threads_; }
  std::string runSummary() const override {
    return "map_not_converged_scans " + std::to_string(not_converged_) + "\nmap_points_last " +
           std::to_string(odometry_.getMapSize()) + "\n";
  }
  void reset() override { odometry_.reset(); }

  pcl_pwclo::SE3 next(const pcl_pwclo::Scan& scan, const pcl_pwclo::SE3&, FrameTiming& timing,
                      bool& converged) override {
    auto t0 = Clock::now();
    const auto cloud = toCloudXYZ(scan);
    timing.preprocess_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    t0 = Clock::now();
    odometry_.registerScan(cloud);
    timing.register_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    converged = odometry_.hasConverged();
    not_converged_ += converged ? 0 : 1;
    return odometry_.getLastMotion().cast<double>();
  }

 private:
  LocalMapOdometry odometry_;
  int threads_;
  std::size_t not_converged_ = 0;
};

}  // namespace

std::unique_ptr<OdometryMethod> makeLocalMapMethod(const RegistrationOptions& options,
                                                   const RefinementOptions& refinement,
                                                   const LocalMapSettings& settings) {
  return std::make_unique<LocalMapMethod>(options, refinement, settings);
}

}  // namespace pcl_pwclo
