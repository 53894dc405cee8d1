// Shared by the fuzz targets: the contract is "a result or a pcl_pwclo::Error, nothing else".
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/logging.h"

#define PWCLO_FUZZ_TARGET(body)                                                             \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {       \
    static const bool quiet = (pcl_pwclo::setWarningSink([](const std::string&) {}), true); \
    (void)quiet;                                                                            \
    const std::string input(reinterpret_cast<const char*>(data), size);                     \
    try {                                                                                   \
      body;                                                                                 \
    } catch (const pcl_pwclo::Error&) {                                                     \
    }                                                                                       \
    return 0;                                                                               \
  }
