// The simulator window's options, shared by `simulate` and `plot`.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "app/cli.h"
#include "drivers/gcode_job.h"
#include "drivers/plot.h"
#include "machine/profile.h"
#include "simulator/simulator.h"
#include "viewer/plot_window.h"

namespace penrelief::app {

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
std::unique_ptr<viewer::PlotWindow> OpenWindowIfAsked(const WindowFlags& flags,
                                                      const machine::MachineProfile& machine,
                                                      const drivers::GcodeJob& job,
                                                      double timeFactor);

// A pause of the job asked on the terminal: the prompt on stderr, the answer
// a line on stdin; a closed stdin aborts.
bool AskAtPause(const drivers::PauseRequest& request);

// A job's pauses put to the person plotting: in `window` when one is open,
// else on the terminal (`beforeAsk` first clears a progress line); on a
// simulator `device` the pen asked for is the one it holds from then on,
// and the job's first pen from the start.
void HookPauses(drivers::PlotOptions& options, const drivers::GcodeJob& job,
                viewer::PlotWindow* window, sim::Simulator* device,
                std::function<void()> beforeAsk = nullptr);

// --preview: the job on the simulator at full speed in `window`, then the
// question whether to send it to `device` (Enter or y on the terminal: yes).
bool PreviewAndAsk(viewer::PlotWindow& window, const machine::MachineProfile& machine,
                   const drivers::GcodeJob& job, const std::string& device);

}  // namespace penrelief::app
