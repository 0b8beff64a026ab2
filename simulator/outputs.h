// What a simulated plot leaves behind: the ink canvas as an image, the pen
// trace as SVG (area millimetres, y down) or JSON (machine millimetres and
// seconds), and the report as JSON.
#pragma once

#include <optional>
#include <string>

#include "core/png_io.h"
#include "simulator/pty_server.h"
#include "simulator/simulator.h"

namespace penrelief::sim {

Image CanvasImage(const Simulator& sim);
std::string TraceSvg(const Simulator& sim, const SimConfig& config);
std::string TraceJson(const Simulator& sim);
// With `link`, the served plotter's link in wall seconds too.
std::string ReportJson(const SimReport& report, const LinkStats* link = nullptr);

// Writes whichever are asked for: the ink PNG, the trace (JSON when the name
// ends in .json, else SVG) and the report. Each file appears whole or not at all.
void WriteOutputs(const Simulator& sim, const SimConfig& config,
                  const std::optional<std::string>& png, const std::optional<std::string>& trace,
                  const std::optional<std::string>& report, const LinkStats* link = nullptr);

}  // namespace penrelief::sim
