// The G-code job's header, written by the toolpath and read back by
// pre-flight: which machine the job was made for.
#pragma once

#include <optional>
#include <string>
#include <string_view>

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

// The comment that starts pen `index`'s part (0-based) of a job with `count`
// pens, with its newline: "; penrelief pen 2/3 'blue' 0.3 mm #1f5fbf". GRBL
// ignores it; `plot` reads it (ParsePenLine) to name the pen at a change.
std::string PenLine(const Pen& pen, size_t index, size_t count);

// The Inkscape layer label of the pen drawn `order`-th (0-based): "2 blue".
// AxiDraw's software plots a layer by the number its name begins with and
// vpype takes the first run of digits as its layer; the pen's name follows.
std::string LayerLabel(const Pen& pen, size_t order);

// A pen line read back: the pen (name, width, colour; the profile's feed and
// dwells are not in it), its 0-based index and the job's pen count.
struct JobPen {
  Pen pen;
  int index = 0, count = 0;
};
// The pen a raw G-code line names, or nothing when it is no pen line.
std::optional<JobPen> ParsePenLine(std::string_view line);

}  // namespace penrelief::machine
