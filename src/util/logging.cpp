#include "pcl_pwclo/util/logging.h"

#include <iostream>
#include <mutex>

namespace pcl_pwclo {
namespace {
std::mutex& sinkMutex() {
  static std::mutex m;
  return m;
}
WarningSink& sinkSlot() {
  static WarningSink sink;
  return sink;
}
}  // namespace

void warn(const std::string& message) {
  std::lock_guard<std::mutex> lock(sinkMutex());
  if (sinkSlot()) {
    sinkSlot()(message);
  } else {
    std::cerr << "pcl_pwclo: warning: " << message << std::endl;
  }
}

WarningSink setWarningSink(WarningSink sink) {
  std::lock_guard<std::mutex> lock(sinkMutex());
  WarningSink previous = std::move(sinkSlot());
  sinkSlot() = std::move(sink);
  return previous;
}

}  // namespace pcl_pwclo
