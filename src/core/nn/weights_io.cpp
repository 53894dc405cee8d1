// Weight files of PWCLO-Net (format: include/pcl_pwclo/nn/weights_io.h).
#include "pcl_pwclo/nn/weights_io.h"

#include <cstring>
#include <map>
#include <sstream>

#include "pcl_pwclo/core/error.h"
#include "pcl_pwclo/core/file_io.h"

namespace pwclo::nn {
namespace {

constexpr char kMagic[8] = {'P', 'W', 'C', 'L', 'O', 'N', 'E', 'T'};
constexpr char kEnd[8] = {'P', 'W', 'C', 'L', 'O', 'E', 'N', 'D'};

template <typename T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}

void putString(std::ostream& o, const std::string& s) {
  put<std::uint64_t>(o, s.size());
  o.write(s.data(), static_cast<std::streamsize>(s.size()));
}

class Reader {
 public:
  Reader(std::string bytes, std::string path) : b_(std::move(bytes)), path_(std::move(path)) {}
  template <typename T>
  T get(const char* what) {
    T v;
    std::memcpy(&v, take(sizeof(T), what), sizeof(T));
    return v;
  }
  const char* take(std::size_t n, const char* what) {
    if (n > b_.size() - pos_)
      throw Error(path_ + ": truncated weight file (ends inside " + what + " at byte " + std::to_string(pos_) +
                  " of " + std::to_string(b_.size()) + "); re-copy or re-export the model");
    const char* p = b_.data() + pos_;
    pos_ += n;
    return p;
  }
  std::string getString(const char* what) {
    const auto n = get<std::uint64_t>(what);
    return std::string(take(n, what), n);
  }
  const std::string& path() const { return path_; }

 private:
  std::string b_, path_;
  std::size_t pos_ = 0;
};

std::map<std::string, torch::Tensor> namedTensors(const PwcloNet& net) {
  std::map<std::string, torch::Tensor> m;
  for (const auto& p : net->named_parameters(true)) m[p.key()] = p.value();
  for (const auto& b : net->named_buffers(true)) m[b.key()] = b.value();
  return m;
}

ModelConfig readHeader(Reader& r) {
  const char* magic = r.take(8, "the magic number");
  if (std::memcmp(magic, kMagic, 8) != 0)
    throw Error(r.path() + ": not a PWCLO-Net weight file (no PWCLONET magic); give a file written by pwclo_model or pwclo_train");
  const auto version = r.get<std::uint32_t>("the format version");
  if (version != kWeightsFormatVersion)
    throw Error(r.path() + ": weight file format version " + std::to_string(version) + ", this build reads version " +
                std::to_string(kWeightsFormatVersion) + "; re-export the model with this build");
  return ModelConfig::deserialize(r.getString("the config"), r.path());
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
        o.write(kMagic, 8);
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
        o.write(kEnd, 8);
      },
      /*binary=*/true);
}

ModelConfig readWeightsConfig(const std::string& path) {
  Reader r(readFileBytes(path), path);
  return readHeader(r);
}

void loadWeightsInto(PwcloNet& net, const std::string& path) {
  Reader r(readFileBytes(path), path);
  const auto cfg = readHeader(r);
  const auto diff = firstDifference(cfg.serialize(), net->config.serialize());
  if (!diff.empty())
    throw Error(path + ": the weight file is for another model configuration (" + diff +
                "); load it with its own config (PoseEstimator / loadWeights build it from the file)");
  auto tensors = namedTensors(net);
  const auto count = r.get<std::uint64_t>("the tensor count");
  if (count != tensors.size())
    throw Error(path + ": the file holds " + std::to_string(count) + " tensors, the network has " +
                std::to_string(tensors.size()) + "; the file does not match this build's network");
  torch::NoGradGuard ng;
  for (std::uint64_t i = 0; i < count; ++i) {
    const auto name = r.getString("a tensor name");
    auto it = tensors.find(name);
    if (it == tensors.end()) throw Error(path + ": unknown tensor '" + name + "' (not in this network)");
    const auto dtype = r.get<std::uint8_t>("a tensor type");
    const auto ndim = r.get<std::uint32_t>("a tensor rank");
    if (ndim > 8) throw Error(path + ": tensor '" + name + "' has a corrupt rank " + std::to_string(ndim));
    std::vector<int64_t> shape(ndim);
    for (auto& s : shape) s = r.get<std::int64_t>("a tensor shape");
    auto& dst = it->second;
    if (shape != dst.sizes().vec())
      throw Error(path + ": tensor '" + name + "' has shape " + c10::str(c10::IntArrayRef(shape)) + ", the network expects " +
                  c10::str(dst.sizes()));
    const auto type = dtype == 1 ? torch::kLong : torch::kFloat;
    if (type != (dst.scalar_type() == torch::kLong ? torch::kLong : torch::kFloat))
      throw Error(path + ": tensor '" + name + "' has the wrong element type");
    const auto bytes = static_cast<std::size_t>(dst.numel()) * (type == torch::kLong ? 8 : 4);
    const char* data = r.take(bytes, ("tensor '" + name + "'").c_str());
    auto src = torch::from_blob(const_cast<char*>(data), shape, torch::TensorOptions().dtype(type)).clone();
    dst.copy_(src);
    tensors.erase(it);
  }
  const char* end = r.take(8, "the end marker");
  if (std::memcmp(end, kEnd, 8) != 0) throw Error(path + ": corrupt weight file (no end marker after the tensors)");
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

}  // namespace pwclo::nn
