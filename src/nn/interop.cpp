#include "nn/interop.h"

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::nn {

torch::Device parseDevice(const std::string& name) {
  if (name == "cpu") return torch::kCPU;
  if (name.rfind("cuda", 0) == 0) {
    if (!torch::cuda::is_available())
      throw Error("device '" + name +
                  "' requested, but this build of libtorch has no CUDA or no CUDA device is visible; "
                  "use device \"cpu\" (or build against a CUDA libtorch with -DTorch_DIR)");
    try {
      return torch::Device(name);
    } catch (const c10::Error&) {
      throw Error("bad device '" + name + "'; use cpu, cuda or cuda:N");
    }
  }
  throw Error("unknown device '" + name + "'; use cpu, cuda or cuda:N");
}

SE3 poseFromTensors(const torch::Tensor& q, const torch::Tensor& t, std::int64_t b) {
  const auto qc = q.to(torch::kCPU, torch::kDouble).contiguous();
  const auto tc = t.to(torch::kCPU, torch::kDouble).contiguous();
  const Quat qq(qc[b][0].item<double>(), qc[b][1].item<double>(), qc[b][2].item<double>(), qc[b][3].item<double>());
  const Vec3 tt(tc[b][0].item<double>(), tc[b][1].item<double>(), tc[b][2].item<double>());
  return makeSE3(quatNormalize(qq), tt);
}

}  // namespace pcl_pwclo::nn
