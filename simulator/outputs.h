// What a simulated plot leaves behind: the ink canvas as an image, the pen
// trace as SVG (area millimetres, y down) or JSON (machine millimetres and
// seconds), and the report as JSON.
#pragma once

#include <string>

#include "core/png_io.h"
#include "simulator/simulator.h"

namespace penrelief::sim {

Image CanvasImage(const Simulator& sim);
std::string TraceSvg(const Simulator& sim, const SimConfig& config);
std::string TraceJson(const Simulator& sim);
std::string ReportJson(const SimReport& report);

}  // namespace penrelief::sim
