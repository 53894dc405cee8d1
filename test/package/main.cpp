// A downstream user's program through the installed package: PWCLORegistration with the installed
// model recovers a known motion of a structured scene. Usage: downstream MODEL_FILE
#include <pcl/common/transforms.h>
#include <pcl_pwclo/registration.h>

#include <cmath>
#include <iostream>
#include <random>

namespace {
// A street: two building fronts, parked boxes and poles, seen by a sensor 1.73 m above the road
// (no ground points: the registration removes them anyway).
pcl::PointCloud<pcl::PointXYZ>::Ptr street(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto add = [&](float x, float y, float z) { cloud->push_back(pcl::PointXYZ(x, y, z)); };
  for (int i = 0; i < 6000; ++i) {  // facades at y = +-9 m with recesses every 7 m
    const float x = -28.f + 56.f * u(rng), z = -1.f + 8.f * u(rng);
    const float recess = std::fmod(std::abs(x), 7.f) < 2.f ? 1.5f : 0.f;
    add(x, (i % 2 ? 9.f : -9.f) + (i % 2 ? recess : -recess), z);
  }
  for (int b = 0; b < 8; ++b)  // parked boxes 4 x 1.8 x 1.5 m
    for (int i = 0; i < 400; ++i) {
      const float cx = -24.f + 6.5f * b, cy = (b % 2 ? 5.5f : -5.5f);
      const int face = i % 3;
      const float a = u(rng), c = u(rng);
      if (face == 0) add(cx - 2.f + 4.f * a, cy - 0.9f, -1.2f + 1.5f * c);
      if (face == 1) add(cx - 2.f, cy - 0.9f + 1.8f * a, -1.2f + 1.5f * c);
      if (face == 2) add(cx - 2.f + 4.f * a, cy - 0.9f + 1.8f * c, 0.3f);
    }
  for (int p = 0; p < 12; ++p)  // poles
    for (int i = 0; i < 60; ++i) {
      const float ang = 6.2832f * u(rng);
      add(-27.f + 4.7f * p + 0.1f * std::cos(ang), (p % 2 ? 7.f : -7.f) + 0.1f * std::sin(ang), -1.f + 5.f * u(rng));
    }
  return cloud;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: downstream MODEL_FILE" << std::endl;
    return 2;
  }
  const auto target = street(1);
  // The sensor moved 0.8 m forward and turned 1 degree left: source = T^-1 * target.
  Eigen::Affine3f T = Eigen::Translation3f(0.8f, 0.f, 0.f) * Eigen::AngleAxisf(0.01745f, Eigen::Vector3f::UnitZ());
  auto source = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  pcl::transformPointCloud(*target, *source, Eigen::Affine3f(T.inverse()));

  pcl_pwclo::PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  reg.setModelPath(argv[1]);
  reg.setInputSource(source);
  reg.setInputTarget(target);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  reg.align(aligned);
  const Eigen::Matrix4f E = T.matrix().inverse() * reg.getFinalTransformation();
  const double t_err = E.topRightCorner<3, 1>().norm();
  const double r_err = std::acos(std::min(1.0, std::max(-1.0, 0.5 * (E.topLeftCorner<3, 3>().trace() - 1.0)))) * 57.29578;
  std::cout << reg.getClassName() << ": known motion 0.8 m / 1 deg recovered to " << t_err * 1000.0 << " mm, "
            << r_err << " deg" << std::endl;
  return reg.hasConverged() && t_err < 0.10 && r_err < 0.5 ? 0 : 1;
}
