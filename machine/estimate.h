// The one job time model: the firmware a profile describes, running the
// G-code with an instant link (fw::EstimateProgram). The toolpath's plot time,
// plot's up-front estimate and per-line clock, and the simulator all boot this
// firmware, so they cannot drift apart.
#pragma once

#include <cstddef>
#include <string>

#include "firmware_host/estimate.h"
#include "firmware_host/settings.h"
#include "machine/profile.h"

namespace penrelief::machine {

// The firmware's settings for the machine a profile describes (what it boots with).
fw::Settings FirmwareSettings(const MachineProfile& m);

// fw::EstimateProgram of `gcode` on that firmware; with `lineDone`, the time
// each line was answered (see fw::EstimateProgram). An M0 (a pen change)
// takes the profile's pen_change.seconds.
fw::EstimateResult EstimateJob(const std::string& gcode, const MachineProfile& m,
                               double* lineDone = nullptr, size_t lineCapacity = 0);

// The plot time of G-code this program generated (with `lineDone`, as
// EstimateJob); a data Error names the line the firmware stalled at or refused.
double EstimatePlotSeconds(const std::string& gcode, const MachineProfile& m,
                           double* lineDone = nullptr, size_t lineCapacity = 0);

}  // namespace penrelief::machine
