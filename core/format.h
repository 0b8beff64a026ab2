// Number formatting for messages: the shortest "%g" form (50, 0.01, 1.5e+06).
#pragma once

#include <cstdio>
#include <string>

namespace penrelief {

inline std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace penrelief
