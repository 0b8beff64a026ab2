// Pre-flight: a parsed job checked against the machine profile before the
// first byte goes to the device. GRBL ships with soft limits off ($20=0), so a
// job made for a larger machine would otherwise drive into the frame.
#pragma once

#include <string>

#include "drivers/gcode_job.h"
#include "machine/profile.h"

namespace penrelief::drivers {

// Throws a data Error naming the job, its first offending line, what is wrong
// and the profile, when: the job's header names another profile; a move ends
// outside the drawable area; a feed exceeds the profile's travel feed; a servo
// pen command sets an S the profile does not use. `text` is the job file.
// `--no-preflight` skips it (the message says so).
void Preflight(const GcodeJob& job, const std::string& text,
               const machine::MachineProfile& machine);
// Preflight as a ParseJob check: the job is refused before its time is estimated.
JobCheck PreflightFor(const machine::MachineProfile& machine);

// The extent part of Preflight alone (the window draws only the area): throws
// a data Error naming the first line whose move ends outside the drawable
// area, or at a position that is not a number, then `why`.
void CheckJobExtent(const GcodeJob& job, const machine::MachineProfile& machine,
                    const std::string& why);

}  // namespace penrelief::drivers
