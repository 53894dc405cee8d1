// The byte layout of PWCLO-Net weight files, without torch (weights_io.h reads and writes the
// tensors): the magic "PWCLONET", a uint32 format version, the ModelConfig text (uint64 length +
// bytes), a uint64 tensor count, per tensor (uint64 length + name, uint8 type 0 float / 1 int64,
// uint32 rank, int64 sizes, the data), and the end marker "PWCLOEND". Little-endian, no padding.
// Torch-free so that the fuzz targets and the tools can parse a header without loading libtorch.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "pcl_pwclo/nn/config.h"

namespace pcl_pwclo::nn {

constexpr std::uint32_t kWeightsFormatVersion = 1;
constexpr char kWeightsMagic[8] = {'P', 'W', 'C', 'L', 'O', 'N', 'E', 'T'};
constexpr char kWeightsEnd[8] = {'P', 'W', 'C', 'L', 'O', 'E', 'N', 'D'};
/// The longest config text a file may hold (the real one is under 1 KiB): a corrupt length field
/// gets an error instead of an allocation of its value.
constexpr std::size_t kMaxConfigBytes = 64 * 1024;
/// Bytes of a file that readWeightsHeader() reads at most.
constexpr std::size_t kMaxHeaderBytes = 8 + 4 + 8 + kMaxConfigBytes;

/// A cursor over the bytes of a weight file; every read past the end throws pcl_pwclo::Error
/// "truncated weight file" naming the path, the section (`what`) and the byte offset.
class WeightsReader {
 public:
  WeightsReader(const std::string& bytes, std::string path) : b_(bytes), path_(std::move(path)) {}
  const char* take(std::size_t n, const char* what);
  template <typename T>
  T get(const char* what);
  std::string getString(const char* what, std::size_t max_size);
  std::size_t offset() const { return pos_; }
  const std::string& path() const { return path_; }

 private:
  const std::string& b_;
  std::string path_;
  std::size_t pos_ = 0;
};

/// Parses magic, version and config at the reader's position; throws pcl_pwclo::Error naming the
/// path for a file that is not a model, of another format version, truncated, or with a bad config.
ModelConfig parseWeightsHeader(WeightsReader& reader);

/// The config of the weight file at `path`, reading at most kMaxHeaderBytes of it (a large file
/// that is not a model costs no more than that). `header_bytes`: where the tensor count starts.
ModelConfig readWeightsHeader(const std::string& path, std::size_t* header_bytes = nullptr);

}  // namespace pcl_pwclo::nn
