// Weight files of PWCLO-Net (format: src/nn/weights_io.h).
#include "nn/weights_io.h"

#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/file_io.h"

namespace pcl_pwclo::nn {
namespace {

template <typename T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}

void putString(std::ostream& o, const std::string& s) {
  put<std::uint64_t>(o, s.size());
  o.write(s.data(), static_cast<std::streamsize>(s.size()));
}

std::map<std::string, torch::Tensor> namedTensors(const PwcloNet& net) {
  std::map<std::string, torch::Tensor> m;
  for (const auto& p : net->named_parameters(true)) m[p.key()] = p.value();
  for (const auto& b : net->named_buffers(true)) m[b.key()] = b.value();
  return m;
}

/// The bytes a file holding `tensors` after a header of `header_bytes` has (the layout in
/// weights_format.h): a longer file is refused before it is read, so memory stays the model's size.
std::uintmax_t expectedFileSize(std::size_t header_bytes, const std::map<std::string, torch::Tensor>& tensors) {
  std::uintmax_t n = header_bytes + 8 + 8;  // + tensor count + end marker
  for (const auto& [name, t] : tensors) {
    const std::uintmax_t element = t.scalar_type() == torch::kLong ? 8 : 4;
    n += 8 + name.size() + 1 + 4 + 8 * static_cast<std::uintmax_t>(t.dim()) +
         element * static_cast<std::uintmax_t>(t.numel());
  }
  return n;
}

std::string firstDifference(const std::string& a, const std::string& b) {
  std::stringstream sa(a), sb(b);
  std::string la, lb;
  while (true) {
    const bool ea = !std::getline(sa, la), eb = !std::getline(sb, lb);
    if (ea && eb) return "";
    if (la != lb) return "file has '" + la + "', the network has '" + lb + "'";
  }
}

}  // namespace

void saveWeights(const PwcloNet& net, const std::string& path) {
  const auto tensors = namedTensors(net);
  writeFileAtomic(
      path,
      [&](std::ostream& o) {
        o.write(kWeightsMagic, 8);
        put<std::uint32_t>(o, kWeightsFormatVersion);
        putString(o, net->config.serialize());
        put<std::uint64_t>(o, tensors.size());
        for (const auto& [name, t] : tensors) {
          putString(o, name);
          const auto c = t.detach().to(torch::kCPU).contiguous();
          put<std::uint8_t>(o, c.scalar_type() == torch::kLong ? 1 : 0);
          const auto cf = c.scalar_type() == torch::kLong ? c : c.to(torch::kFloat);
          put<std::uint32_t>(o, static_cast<std::uint32_t>(cf.dim()));
          for (auto s : cf.sizes()) put<std::int64_t>(o, s);
          o.write(static_cast<const char*>(cf.data_ptr()), static_cast<std::streamsize>(cf.nbytes()));
        }
        o.write(kWeightsEnd, 8);
      },
      /*binary=*/true);
}

ModelConfig readWeightsConfig(const std::string& path) {
  return readWeightsHeader(path);
}

void loadWeightsInto(PwcloNet& net, const std::string& path) {
  std::size_t header_bytes = 0;
  const auto cfg = readWeightsHeader(path, &header_bytes);
  const auto diff = firstDifference(cfg.serialize(), net->config.serialize());
  if (!diff.empty())
    throw Error(path + ": the weight file is for another model configuration (" + diff +
                "); load it with its own config (PoseEstimator / loadWeights build it from the file)");
  {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    const auto expected = expectedFileSize(header_bytes, namedTensors(net));
    if (!ec && size > expected)
      throw Error(path + ": " + std::to_string(size) + " bytes, but a model of its configuration takes " +
                  std::to_string(expected) + "; the file has trailing data or is not one model; re-export it");
  }
  const std::string file = readFileBytes(path);
  WeightsReader r(file, path);
  parseWeightsHeader(r);
  auto tensors = namedTensors(net);
  const auto count = r.get<std::uint64_t>("the tensor count");
  if (count != tensors.size())
    throw Error(path + ": the file holds " + std::to_string(count) + " tensors, the network has " +
                std::to_string(tensors.size()) + "; the file does not match this build's network");
  // Check the whole file before the first copy: a bad file leaves `net` as it was (no half-loaded
  // network). The sources point into `file` (no second copy of the weights).
  std::vector<std::pair<torch::Tensor, torch::Tensor>> staged;
  staged.reserve(tensors.size());
  for (std::uint64_t i = 0; i < count; ++i) {
    const auto name = r.getString("a tensor name", 4096);
    auto it = tensors.find(name);
    if (it == tensors.end()) throw Error(path + ": unknown tensor '" + name + "' (not in this network)");
    const auto dtype = r.get<std::uint8_t>("a tensor type");
    if (dtype > 1) throw Error(path + ": tensor '" + name + "' has a corrupt element type " + std::to_string(dtype));
    const auto ndim = r.get<std::uint32_t>("a tensor rank");
    if (ndim > 8) throw Error(path + ": tensor '" + name + "' has a corrupt rank " + std::to_string(ndim));
    std::vector<int64_t> shape(ndim);
    for (auto& s : shape) s = r.get<std::int64_t>("a tensor shape");
    auto& dst = it->second;
    if (shape != dst.sizes().vec())
      throw Error(path + ": tensor '" + name + "' has shape " + c10::str(c10::IntArrayRef(shape)) +
                  ", the network expects " + c10::str(dst.sizes()));
    const auto type = dtype == 1 ? torch::kLong : torch::kFloat;
    if (type != (dst.scalar_type() == torch::kLong ? torch::kLong : torch::kFloat))
      throw Error(path + ": tensor '" + name + "' has the wrong element type");
    const auto bytes = static_cast<std::size_t>(dst.numel()) * (type == torch::kLong ? 8 : 4);
    const char* data = r.take(bytes, ("tensor '" + name + "'").c_str());
    staged.emplace_back(dst, torch::from_blob(const_cast<char*>(data), shape, torch::TensorOptions().dtype(type)));
    tensors.erase(it);
  }
  const char* end = r.take(8, "the end marker");
  if (std::memcmp(end, kWeightsEnd, 8) != 0)
    throw Error(path + ": corrupt weight file (no end marker after the tensors)");
  torch::NoGradGuard ng;
  for (auto& [dst, src] : staged) dst.copy_(src);
}

PwcloNet loadWeights(const std::string& path) {
  PwcloNet net{nullptr};
  try {
    net = PwcloNet(readWeightsConfig(path));
  } catch (const Error& e) {
    const std::string m = e.what();
    if (m.rfind(path, 0) == 0) throw;
    throw Error(path + ": " + m);
  }
  loadWeightsInto(net, path);
  return net;
}

void copyWeights(const PwcloNet& from, PwcloNet& to) {
  const auto src = namedTensors(from);
  auto dst = namedTensors(to);
  torch::NoGradGuard ng;
  for (auto& [name, t] : dst) {
    const auto it = src.find(name);
    if (it == src.end() || !it->second.sizes().equals(t.sizes()))
      throw Error("copyWeights: tensor " + name + " differs between the networks (N = " +
                  std::to_string(from->config.num_points) + " and N = " + std::to_string(to->config.num_points) + ")");
    t.copy_(it->second.to(t.device()));
  }
}

PwcloNet withNumPoints(const PwcloNet& from, int num_points) {
  PwcloNet to(from->config.withNumPoints(num_points));
  copyWeights(from, to);  // the shapes depend on no point count (ModelConfig::withNumPoints)
  to->train(from->is_training());
  return to;
}

}  // namespace pcl_pwclo::nn
