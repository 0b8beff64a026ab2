// The toolpath stage as the commands use it: a rendered StrokeSet as a
// Drawing, and the stage's statistics as JSON and a console line.
#pragma once

#include <string>

#include "core/json.h"
#include "machine/profile.h"
#include "render/lines/strokes.h"
#include "toolpath/toolpath.h"

namespace penrelief::app {

void WriteToolpathStats(JsonWriter& w, const toolpath::ToolpathStats& s,
                        const machine::MachineProfile& m);
void PrintToolpathSummary(const toolpath::ToolpathStats& s, const std::string& gcodePath,
                          const machine::MachineProfile& m);

}  // namespace penrelief::app
