// The simulator window: the machine's bed to scale with the ink as the pen
// lays it, the pen, pen-up travel, and a status line; keys for the time
// factor, feed hold and abort. It watches an in-process simulator (its
// moves, through an observer) or follows a device (from the job and the
// device's status reports). The plot runs on its own thread; the window never
// holds the streamer up.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/plot.h"
#include "machine/profile.h"
#include "simulator/simulator.h"
#include "viewer/device_follow.h"
#include "viewer/plot_feed.h"
#include "viewer/plot_watch.h"
#include "viewer/view_model.h"

namespace penrelief::viewer {

struct PlotWindowOptions {
  std::string title = "penrelief";
  int width = 1280, height = 800;
  bool visible = true;
  bool exitWhenDone = false;              // close once the plot has ended and is drawn
  std::optional<std::string> screenshot;  // the last frame, as PNG
  double timeFactor = 0;  // the simulator's speed at the start (0: as fast as it goes)
};

// Milliseconds each frame took to build, draw and present (the pause to the next frame excluded).
struct FrameStats {
  std::vector<double> workMs;
};

// The keys: 1, 2, 3, 4 set 1x, 10x, 100x and as fast as the CPU allows (the
// simulator only); space holds the feed and resumes it; t shows or hides the
// pen-up travel; Esc (or closing the window) aborts as Ctrl-C does.
enum class WindowKey { None, Speed1, Speed10, Speed100, SpeedMax, Hold, Travel, Abort, Confirm };
WindowKey KeyAction(int glfwKey);

// Throws a data Error naming DISPLAY when the process has no display, so a
// command can refuse before it starts a plot.
void RequireDisplay();

class PlotWindow {
 public:
  // Opens the window (RequireDisplay first). `machine` gives the bed.
  PlotWindow(const machine::MachineProfile& machine, const PlotWindowOptions& options);
  ~PlotWindow();
  PlotWindow(const PlotWindow&) = delete;
  PlotWindow& operator=(const PlotWindow&) = delete;

  // The next Run shows `sim` (fresh paper): returns the link to plot on, `link`
  // paced by the time keys, feeding the window after each read.
  std::unique_ptr<drivers::Transport> WatchSimulator(sim::Simulator& sim, drivers::Transport& link);
  // The next Run follows a device through `job` (fresh paper); `job` must outlive Run.
  void FollowDevice(const drivers::GcodeJob& job);
  // Adds the window's hooks to a plot's options (progress, hold, abort).
  void Hook(drivers::PlotOptions& options);
  // Runs `plot` on a second thread while the window runs on this one, and
  // returns its result (rethrowing its exception) once the plot has ended and
  // been drawn, and the window is closed, or at once with `returnWhenDone`,
  // the options' exitWhenDone, an abort (Esc, Ctrl-C) or an exception.
  drivers::PlotResult Run(const std::function<drivers::PlotResult()>& plot,
                          bool returnWhenDone = false);
  // Shows `question` until Enter (true) or Esc or closing the window (false);
  // `answer` may answer first from elsewhere (a terminal): 1 yes, 0 no, -1 not yet.
  bool Ask(const std::string& question, const std::function<int()>& answer);
  // From the plot's thread during Run: shows `question` (a pen change) and
  // waits for Enter (true) or Esc or closing the window (false).
  bool AskFromPlot(const std::string& question);
  // Whether the user pressed Esc or closed the window during the last Run.
  bool Aborted() const;
  const FrameStats& Stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace penrelief::viewer
