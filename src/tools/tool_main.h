// The one entry of every command-line tool (src/tools/{net,pcl}/pwclo_*.cpp): runs the tool's
// body and turns a pcl_pwclo::Error (bad input; its message names the file, the value and what to do)
// into "NAME: error: MESSAGE" on stderr and exit status 1.
#pragma once

#include <functional>
#include <iostream>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::tools {

/// body's return value, or 1 after printing a pcl_pwclo::Error (and calling on_error, if given).
inline int runTool(const char* name, const std::function<int()>& body, const std::function<void()>& on_error = {}) {
  try {
    return body();
  } catch (const pcl_pwclo::Error& e) {
    std::cerr << name << ": error: " << e.what() << std::endl;
    if (on_error) on_error();
    return 1;
  }
}

}  // namespace pcl_pwclo::tools
