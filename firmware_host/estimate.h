// Offline plot-time estimate for the toolpath stage: the firmware's own
// parser, planner and executor over a whole program with an infinitely fast
// link, so the result is the plot time the simulator reports when the planner
// is never starved.
#pragma once

#include <cstddef>

#include "firmware_host/settings.h"

namespace penrelief::fw {

// Past this much plot time (over three years) the estimate stops: no drawing
// takes it, and a clock that far out cannot resolve a block's end.
constexpr double kEstimateHorizonS = 1e8;

struct EstimateResult {
  double seconds = 0;
  double dwellSeconds = 0;            // of it, in G4 dwells
  double stopDelaySeconds = 0;        // of it, in GRBL's $1 stop delays (the rest is motion)
  double pauseSeconds = 0;            // of it, in M0 pauses (pen changes)
  long long pauses = 0;               // M0 pauses resumed
  double penDownMm = 0, penUpMm = 0;  // xy distance with the pen down / up
  long long penLifts = 0;             // pen-down to pen-up changes
  long long lines = 0;                // non-empty lines
  int errorLine = 0;                  // 1-based line of the first error (0: none)
  int errorCode = 0;                  // its error:N, or -N for ALARM:N (the estimate stops there)
  bool stalled = false;               // the program waits for ever (say, a feed hold in a comment)
  bool pastHorizon = false;           // stopped at kEstimateHorizonS ...
  int horizonLine = 0;                // ... while this line (1-based) was the last one fed
  long long clockSteps = 0;           // event steps of the virtual clock: a few per block, whatever
                                      // the virtual time
};

// Runs the firmware's own parser, planner and executor over a whole G-code program with an
// infinitely fast link: the plot time the simulator reports when the planner is never starved.
// Soft limits are off; the machine starts idle at the origin with the pen up.
// With `lineDone`, entry i (up to `lineCapacity`) gets the time line i+1 was answered: the
// plot's progress clock, one number with the total. An M0 pause lasts `pauseSeconds` and then
// resumes, as a cycle start after a pen change would; a negative time: the program waits for
// ever there (stalled).
EstimateResult EstimateProgram(const Settings& settings, const char* gcode, size_t length,
                               double* lineDone = nullptr, size_t lineCapacity = 0,
                               double pauseSeconds = -1.0);

}  // namespace penrelief::fw
