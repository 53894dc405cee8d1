#include "train/distributed.h"

#include <cstdlib>
#include <string>

#include "nn/mlp.h"
#include "pcl_pwclo/util/error.h"

#ifdef PWCLO_WITH_GLOO
#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#endif

namespace pcl_pwclo {

struct Distributed::Impl {
#ifdef PWCLO_WITH_GLOO
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
#endif
};

namespace {
std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}
}  // namespace

Distributed::Distributed(int rank, int world_size) : rank_(rank), world_size_(world_size) {
  if (world_size < 1 || rank < 0 || rank >= world_size) {
    throw Error("distributed: rank " + std::to_string(rank) + " must lie in [0, world size " +
                std::to_string(world_size) + ")");
  }
  if (world_size == 1) return;
#ifdef PWCLO_WITH_GLOO
  impl_ = std::make_unique<Impl>();
  try {
    const std::string file = env("PWCLO_DIST_FILE");
    if (!file.empty()) {
      impl_->store = c10::make_intrusive<c10d::FileStore>(file, world_size);
    } else {
      const std::string addr = env("MASTER_ADDR"), port = env("MASTER_PORT");
      if (addr.empty() || port.empty()) {
        throw Error("distributed: set MASTER_ADDR and MASTER_PORT (or PWCLO_DIST_FILE) for " +
                    std::to_string(world_size) + " ranks");
      }
      c10d::TCPStoreOptions so;
      so.port = static_cast<std::uint16_t>(std::stoi(port));
      so.isServer = rank == 0;
      so.numWorkers = world_size;
      impl_->store = c10::make_intrusive<c10d::TCPStore>(addr, so);
    }
    auto options = c10d::ProcessGroupGloo::Options::create();
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, rank, world_size, options);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(std::string("distributed: cannot set up the Gloo process group (") + e.what() + ")");
  }
#else
  throw Error(
      "distributed training needs a libtorch with c10d Gloo; this build has none (configure with libgloo-dev "
      "installed)");
#endif
}

Distributed::~Distributed() = default;

void Distributed::broadcastParameters(torch::nn::Module& module) {
  if (!enabled()) return;
#ifdef PWCLO_WITH_GLOO
  torch::NoGradGuard no_grad;
  std::vector<at::Tensor> tensors;
  for (auto& p : module.parameters()) tensors.push_back(p.data());
  for (auto& b : module.buffers()) tensors.push_back(b);
  for (auto& t : tensors) {
    std::vector<at::Tensor> one{t};
    impl_->group->broadcast(one)->wait();
  }
#endif
}

bool Distributed::anyRank(bool flag) {
  if (!enabled()) return flag;
#ifdef PWCLO_WITH_GLOO
  std::vector<at::Tensor> one{torch::full({1}, flag ? 1.0f : 0.0f)};
  c10d::AllreduceOptions max;
  max.reduceOp = c10d::ReduceOp::MAX;
  impl_->group->allreduce(one, max)->wait();
  return one[0].item<float>() > 0.5f;
#else
  return flag;
#endif
}

void Distributed::allReduceGradients(torch::nn::Module& module) {
  if (!enabled()) return;
#ifdef PWCLO_WITH_GLOO
  torch::NoGradGuard no_grad;
  std::vector<at::Tensor> grads;
  for (auto& p : module.parameters()) {
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    grads.push_back(p.grad());
  }
  at::Tensor flat = torch::cat([&] {
    std::vector<at::Tensor> v;
    for (auto& g : grads) v.push_back(g.reshape({-1}));
    return v;
  }());
  std::vector<at::Tensor> one{flat};
  impl_->group->allreduce(one)->wait();
  flat.div_(world_size_);
  std::int64_t offset = 0;
  for (auto& g : grads) {
    const std::int64_t n = g.numel();
    g.copy_(flat.slice(0, offset, offset + n).view_as(g));
    offset += n;
  }
#endif
}

void Distributed::allReduceSum(torch::Tensor& t) {
  if (!enabled()) return;
#ifdef PWCLO_WITH_GLOO
  std::vector<at::Tensor> one{t};
  impl_->group->allreduce(one)->wait();
#endif
}

void Distributed::barrier() {
  if (!enabled()) return;
#ifdef PWCLO_WITH_GLOO
  impl_->group->barrier()->wait();
#endif
}

CrossRankBatchNorm::CrossRankBatchNorm(torch::nn::Module& module, Distributed& dist, bool enabled)
    : module_(module), enabled_(enabled && dist.enabled()) {
  if (enabled_) nn::setCrossRankSum(module_, [&dist](torch::Tensor& t) { dist.allReduceSum(t); });
}

CrossRankBatchNorm::~CrossRankBatchNorm() {
  if (enabled_) nn::setCrossRankSum(module_, {});
}

}  // namespace pcl_pwclo
