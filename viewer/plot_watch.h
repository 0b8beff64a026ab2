// A plot watched from a window: the plot runs on its own thread and reports
// into a PlotFeed; the window's keys come back through PlotControls as
// the streamer's own hooks (feed hold and resume as '!' and '~', abort as
// Ctrl-C does it). Nothing here waits for the viewer.
#pragma once

#include <atomic>
#include <functional>
#include <memory>

#include "drivers/plot.h"
#include "drivers/transport.h"
#include "viewer/plot_feed.h"

namespace penrelief::viewer {

// Set by the window's thread, read by the plot's.
struct PlotControls {
  std::atomic<double> timeFactor{0};    // in-process simulator: 1 real time, 0 as fast as it goes
  std::atomic<bool> holdWanted{false};  // space toggles it; the stream sends '!' or '~' to match
  std::atomic<bool> abort{false};       // Esc or closing the window: stop as Ctrl-C's abort does
};

// The simulator's link paced to wall time by `factor` (read at every Read,
// so it can change while the plot runs); `afterRead` runs after each inner
// Read on the plot's thread.
std::unique_ptr<drivers::Transport> PaceTransport(drivers::Transport& inner,
                                                  const std::atomic<double>& factor,
                                                  std::function<void()> afterRead);

DeviceReport ToDeviceReport(const drivers::GrblStatus& status);

// Adds to `opt` what the window needs: progress into `feed`, hold and abort
// from `controls`. The hooks `opt` already has keep working.
void WatchPlot(drivers::PlotOptions& opt, PlotFeed& feed, PlotControls& controls);

}  // namespace penrelief::viewer
