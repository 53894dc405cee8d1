// The byte layout of weight files (include/pcl_pwclo/nn/weights_format.h); no torch.
#include "pcl_pwclo/nn/weights_format.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::nn {

const char* WeightsReader::take(std::size_t n, const char* what) {
  if (n > b_.size() - pos_)
    throw Error(path_ + ": truncated weight file (ends inside " + what + " at byte " + std::to_string(pos_) + " of " +
                std::to_string(b_.size()) + "); re-copy or re-export the model");
  const char* p = b_.data() + pos_;
  pos_ += n;
  return p;
}

template <typename T>
T WeightsReader::get(const char* what) {
  T v;
  std::memcpy(&v, take(sizeof(T), what), sizeof(T));
  return v;
}
template std::uint8_t WeightsReader::get<std::uint8_t>(const char*);
template std::uint32_t WeightsReader::get<std::uint32_t>(const char*);
template std::uint64_t WeightsReader::get<std::uint64_t>(const char*);
template std::int64_t WeightsReader::get<std::int64_t>(const char*);

std::string WeightsReader::getString(const char* what, std::size_t max_size) {
  const auto n = get<std::uint64_t>(what);
  if (n > max_size)
    throw Error(path_ + ": corrupt weight file (" + what + " at byte " + std::to_string(pos_ - 8) + " claims " +
                std::to_string(n) + " bytes, at most " + std::to_string(max_size) + " are possible)");
  return std::string(take(static_cast<std::size_t>(n), what), static_cast<std::size_t>(n));
}

ModelConfig parseWeightsHeader(WeightsReader& r) {
  const char* magic = r.take(8, "the magic number");
  if (std::memcmp(magic, kWeightsMagic, 8) != 0)
    throw Error(r.path() +
                ": not a PWCLO-Net weight file (no PWCLONET magic); give a file written by pwclo_model or pwclo_train");
  const auto version = r.get<std::uint32_t>("the format version");
  if (version != kWeightsFormatVersion)
    throw Error(r.path() + ": weight file format version " + std::to_string(version) + ", this build reads version " +
                std::to_string(kWeightsFormatVersion) + "; re-export the model with this build");
  return ModelConfig::deserialize(r.getString("the config", kMaxConfigBytes), r.path());
}

ModelConfig readWeightsHeader(const std::string& path, std::size_t* header_bytes) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": file not found (check the path)");
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": is a folder, expected a weight file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading (" + std::strerror(errno) + ")");
  std::string bytes(kMaxHeaderBytes, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  WeightsReader r(bytes, path);
  ModelConfig config = parseWeightsHeader(r);
  if (header_bytes) *header_bytes = r.offset();
  return config;
}

}  // namespace pcl_pwclo::nn
