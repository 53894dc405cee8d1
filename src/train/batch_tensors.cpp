#include "train/batch_tensors.h"

#include <cstring>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {

BatchTensors toTensors(const std::vector<PairSample>& batch, const torch::Device& device) {
  const auto B = static_cast<std::int64_t>(batch.size());
  const auto N = batch.front().pc1.rows();
  BatchTensors t;
  t.pc1 = torch::empty({B, N, 3});
  t.pc2 = torch::empty({B, N, 3});
  t.q_gt = torch::empty({B, 4});
  t.t_gt = torch::empty({B, 3});
  const bool moving = !batch.front().moving1.empty();
  if (moving) t.moving1 = torch::empty({B, N});
  for (std::int64_t b = 0; b < B; ++b) {
    const PairSample& s = batch[static_cast<std::size_t>(b)];
    std::memcpy(t.pc1[b].data_ptr<float>(), s.pc1.data(), sizeof(float) * std::size_t(N) * 3);
    std::memcpy(t.pc2[b].data_ptr<float>(), s.pc2.data(), sizeof(float) * std::size_t(N) * 3);
    for (int k = 0; k < 4; ++k) t.q_gt[b][k] = float(s.q_gt[k]);
    for (int k = 0; k < 3; ++k) t.t_gt[b][k] = float(s.t_gt[k]);
    if (moving) {
      if (s.moving1.size() != std::size_t(N))
        throw Error("toTensors: pair " + s.sequence + "/" + std::to_string(s.frame) + " has " +
                    std::to_string(s.moving1.size()) + " motion labels for " + std::to_string(N) + " points");
      std::memcpy(t.moving1[b].data_ptr<float>(), s.moving1.data(), sizeof(float) * std::size_t(N));
    }
  }
  t.pc1 = t.pc1.to(device);
  t.pc2 = t.pc2.to(device);
  t.q_gt = t.q_gt.to(device);
  t.t_gt = t.t_gt.to(device);
  if (moving) t.moving1 = t.moving1.to(device);
  return t;
}

}  // namespace pcl_pwclo
