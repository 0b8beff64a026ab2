// The toolpath stage as the commands use it: a rendered StrokeSet as a
// Drawing, and the stage's statistics as JSON and a console line.
#pragma once

#include <string>

#include "core/json.h"
#include "core/machine.h"
#include "render/strokes.h"
#include "toolpath/toolpath.h"

namespace penrelief {

Drawing DrawingFromStrokes(const StrokeSet& set);
void WriteToolpathStats(JsonWriter& w, const ToolpathStats& s, const MachineProfile& m);
void PrintToolpathSummary(const ToolpathStats& s, const std::string& gcodePath);

}  // namespace penrelief
