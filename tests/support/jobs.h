// Helpers for the driver tests: scratch folders, the default machine,
// synthetic plot jobs, and running the real binary.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "machine/profile.h"
#include "tests/support/test_util.h"

namespace penrelief::testing {

using Scratch = test::ScratchDir;

// The default machine profile (a servo-pen A4 plotter).
machine::MachineProfile Servo();

// A servo-pen job of `strokes` random polylines of `stepMm` segments inside
// the A4 area (seeded).
std::string MakeJob(uint32_t seed, int strokes, int pointsPerStroke = 12, double stepMm = 3.0);
// The same for a Z-pen machine homed to the top-left (y negative), A3 landscape.
std::string MakeZJob(uint32_t seed, int strokes, int pointsPerStroke = 12, double stepMm = 3.0);

using test::RunResult;
// The binary, killed after `timeoutS` (driver tests can hang on a device).
inline RunResult RunPenrelief(const std::vector<std::string>& args, double timeoutS = 120) {
  return test::RunPenrelief(args, timeoutS);
}

}  // namespace penrelief::testing
