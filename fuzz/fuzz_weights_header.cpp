// The header of a model weight file (magic, format version, ModelConfig text; weights_format.h):
// a config or a pcl_pwclo::Error. Every accepted config passes validate() again and round-trips
// through serialize() (the loader compares configs by their text).
#include <cstdlib>

#include "fuzz_common.h"
#include "pcl_pwclo/nn/weights_format.h"

PWCLO_FUZZ_TARGET({
  pcl_pwclo::nn::WeightsReader reader(input, "model.pwclo");
  const auto config = pcl_pwclo::nn::parseWeightsHeader(reader);
  config.validate();
  if (reader.offset() > input.size()) std::abort();
  const auto again = pcl_pwclo::nn::ModelConfig::deserialize(config.serialize(), "round trip");
  if (again.serialize() != config.serialize()) std::abort();
})
