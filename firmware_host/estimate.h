// Offline plot-time estimate for the toolpath stage: the firmware's own
// parser, planner and executor over a whole program with an infinitely fast
// link, so the result is the plot time the simulator reports when the planner
// is never starved.
#pragma once

#include <cstddef>

#include "firmware_host/settings.h"

namespace penrelief::fw {

struct EstimateResult {
  double seconds = 0;
  double penDownMm = 0, penUpMm = 0;  // xy distance with the pen down / up
  long long penLifts = 0;             // pen-down to pen-up changes
  long long lines = 0;                // non-empty lines
  int errorLine = 0;                  // 1-based line of the first error (0: none)
  int errorCode = 0;                  // its error:N, or -N for ALARM:N (the estimate stops there)
  bool stalled = false;               // the program waits for ever (say, a feed hold in a comment)
};

// Runs the firmware's own parser, planner and executor over a whole G-code program with an
// infinitely fast link: the plot time the simulator reports when the planner is never starved.
// Soft limits are off; the machine starts idle at the origin with the pen up.
EstimateResult EstimateProgram(const Settings& settings, const char* gcode, size_t length);

}  // namespace penrelief::fw
