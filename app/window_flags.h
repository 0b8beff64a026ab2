// The simulator window's options, shared by `simulate` and `plot`.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "app/cli.h"
#include "core/machine.h"
#include "drivers/gcode_job.h"
#include "simulator/window/plot_window.h"

namespace penrelief {

// Options every command with a window takes.
inline const std::set<std::string> kWindowValueOptions = {"--screenshot"};
inline const std::set<std::string> kWindowFlagOptions = {"--window", "--exit-when-done"};

struct WindowFlags {
  bool window = false, exitWhenDone = false, preview = false;
  std::optional<std::string> screenshot;
};

// Reads and checks them: --screenshot and --exit-when-done need --window (or --preview).
WindowFlags ReadWindowFlags(const ParsedArgs& args, const std::string& command);

// With --window or --preview: refuses a job that leaves the machine's area,
// then opens the window (a one-line Error naming DISPLAY without a display);
// nullptr otherwise. Before any byte of the plot is sent.
std::unique_ptr<sim::PlotWindow> OpenWindowIfAsked(const WindowFlags& flags,
                                                   const MachineProfile& machine,
                                                   const GcodeJob& job, double timeFactor);

// --preview: the job on the simulator at full speed in `window`, then the
// question whether to send it to `device` (Enter or y on the terminal: yes).
bool PreviewAndAsk(sim::PlotWindow& window, const MachineProfile& machine, const GcodeJob& job,
                   const std::string& device);

}  // namespace penrelief
