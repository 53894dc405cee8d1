// pwclo_poses: inspect and convert trajectory files (KITTI <-> TUM, camera <-> LiDAR frame).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/util/error.h"
#include "tools/tool_main.h"

int main(int argc, char** argv) {
  CLI::App app{
      "pwclo_poses - inspect and convert trajectory files.\n\n"
      "Prints the frame count and path length of each KITTI pose file given; with --out, writes the\n"
      "trajectory in KITTI or TUM format, optionally converted between the camera frame of KITTI's\n"
      "ground truth and the LiDAR frame with a calib.txt's Tr (T_lidar = Tr^-1 T_cam Tr).\n\n"
      "Examples:\n"
      "  pwclo_poses data/kitti_gt_poses/*.txt\n"
      "  pwclo_poses data/kitti_gt_poses/04.txt --out 04.tum --format tum --times times.txt\n"
      "  pwclo_poses 00.txt --out 00_lidar.txt --to-lidar --calib sequences/00/calib.txt\n"};
  std::vector<std::string> inputs;
  std::string out, format = "kitti", times_path, calib_path;
  bool to_lidar = false, to_camera = false;
  app.add_option("poses", inputs, "KITTI pose files (12 numbers a line)")->required()->check(CLI::ExistingFile);
  app.add_option("--out", out, "write the (single) input trajectory here");
  app.add_option("--format", format, "output format: kitti or tum")->check(CLI::IsMember({"kitti", "tum"}));
  app.add_option("--times", times_path, "times.txt for TUM timestamps (default: 0.1 s per frame)");
  app.add_option("--calib", calib_path, "calib.txt whose Tr converts frames (default: KITTI sequence 00's)");
  app.add_flag("--to-lidar", to_lidar, "convert camera-frame poses to the LiDAR frame");
  app.add_flag("--to-camera", to_camera, "convert LiDAR-frame poses to the camera frame");
  CLI11_PARSE(app, argc, argv);
  return pcl_pwclo::tools::runTool("pwclo_poses", [&]() -> int {
    if (to_lidar && to_camera) throw pcl_pwclo::Error("--to-lidar and --to-camera exclude each other; choose one");
    if (!out.empty() && inputs.size() != 1)
      throw pcl_pwclo::Error("--out converts one trajectory; give exactly one input file");
    double total = 0.0;
    std::size_t frames = 0;
    for (const auto& path : inputs) {
      const auto poses = pcl_pwclo::readPosesKitti(path);
      const double length = pcl_pwclo::pathLength(poses);
      std::printf("%-40s %7zu frames  %10.1f m\n", path.c_str(), poses.size(), length);
      total += length;
      frames += poses.size();
    }
    if (inputs.size() > 1) std::printf("%-40s %7zu frames  %10.1f m\n", "total", frames, total);
    if (!out.empty()) {
      auto poses = pcl_pwclo::readPosesKitti(inputs[0]);
      const pcl_pwclo::SE3 Tr =
          calib_path.empty() ? pcl_pwclo::kittiSequence00Calibration().Tr : pcl_pwclo::readCalibration(calib_path).Tr;
      for (auto& P : poses) {
        if (to_lidar) P = pcl_pwclo::cameraToLidar(P, Tr);
        if (to_camera) P = pcl_pwclo::lidarToCamera(P, Tr);
      }
      if (format == "kitti") {
        pcl_pwclo::writePosesKitti(out, poses);
      } else {
        std::vector<double> times;
        if (!times_path.empty()) {
          times = pcl_pwclo::readTimes(times_path);
          if (times.size() != poses.size()) {
            throw pcl_pwclo::Error(times_path + ": " + std::to_string(times.size()) + " times for " +
                                   std::to_string(poses.size()) + " poses in " + inputs[0]);
          }
        } else {
          for (std::size_t i = 0; i < poses.size(); ++i) times.push_back(0.1 * double(i));
        }
        pcl_pwclo::writePosesTum(out, poses, times);
      }
      std::printf("wrote %s (%s, %zu poses)\n", out.c_str(), format.c_str(), poses.size());
    }
    return 0;
  });
}
