// Quaternion operations on tensors (docs/spec/network-spec.md §1.4 step 5, §1.5).
#include "nn/quaternion.h"

namespace pcl_pwclo::nn {

torch::Tensor quatMultiply(const torch::Tensor& a, const torch::Tensor& b) {
  const auto aw = a.select(-1, 0), ax = a.select(-1, 1), ay = a.select(-1, 2), az = a.select(-1, 3);
  const auto bw = b.select(-1, 0), bx = b.select(-1, 1), by = b.select(-1, 2), bz = b.select(-1, 3);
  return torch::stack({aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                       aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw},
                      -1);
}

torch::Tensor quatInverse(const torch::Tensor& q) {
  const auto sign = torch::tensor({1.f, -1.f, -1.f, -1.f}, q.options());
  return q * sign / (q.pow(2).sum(-1, true) + 1e-10);
}

torch::Tensor quatRotate(const torch::Tensor& q, const torch::Tensor& points) {
  const auto N = points.size(1);
  const auto qe = q.unsqueeze(1).expand({q.size(0), N, 4});
  const auto p4 = torch::cat({torch::zeros_like(points.narrow(-1, 0, 1)), points}, -1);
  return quatMultiply(quatMultiply(qe, p4), quatInverse(qe)).narrow(-1, 1, 3);
}

torch::Tensor normalizeQuat(const torch::Tensor& q) {
  return q / (torch::sqrt(q.pow(2).sum(-1, true) + 1e-10) + 1e-10);
}

}  // namespace pcl_pwclo::nn
