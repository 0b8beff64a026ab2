// Whether a job stays inside the machine's drawable area (work coordinates
// taken as machine coordinates, as the toolpath writes them).
#pragma once

#include "core/machine.h"
#include "drivers/gcode_job.h"

namespace penrelief {

// Throws a data Error naming the job, the first line whose end point leaves
// the area, and the profile.
void CheckJobInArea(const GcodeJob& job, const MachineProfile& machine);

}  // namespace penrelief
