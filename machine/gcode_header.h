// The G-code job's header, written by the toolpath and read back by
// pre-flight: which machine the job was made for.
#pragma once

#include <string>

#include "machine/profile.h"

namespace penrelief::machine {

// Text safe inside a G-code comment: printable ASCII without GRBL's real-time
// characters (?, !, ~), which the firmware acts on even inside comments, and
// without the parentheses that would end a comment.
std::string CommentSafe(const std::string& s);

// The job's first line, "; penrelief toolpath for NAME", with its newline.
std::string HeaderLine(const MachineProfile& m);

// The machine name a job's first line gives; empty when it has no such line.
std::string JobProfileName(const std::string& text);

// Whether a job whose header names `made` (JobProfileName) was made for `m`.
bool MadeFor(const std::string& made, const MachineProfile& m);

}  // namespace penrelief::machine
