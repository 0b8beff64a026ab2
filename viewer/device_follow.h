// A real device's plot, for the window, from what the host knows: the job's
// own geometry up to the lines the device has finished, and the part of the
// current line up to the position its latest status report gives. Runs on
// the window's thread, from the feed's status; the streamer never waits on it.
#pragma once

#include <cstdint>
#include <vector>

#include "drivers/gcode_job.h"
#include "machine/profile.h"
#include "simulator/simulator.h"
#include "viewer/plot_feed.h"

namespace penrelief::viewer {

class DeviceFollower {
 public:
  // `job` must outlive the follower.
  DeviceFollower(const drivers::GcodeJob& job, const machine::MachineProfile& machine);

  // Appends the moves the device has made since the last call (lines before
  // status.linesDone whole, the current one up to the reported position, all
  // of the job once status.finished) and sets the pen's place and state in
  // `status`. Lines are never drawn twice in full.
  void Update(FeedStatus& status, std::vector<ViewMove>& out);

 private:
  void Line(int64_t k, double toX, double toY, std::vector<ViewMove>& out);
  const drivers::GcodeJob& job_;
  sim::SimConfig area_;
  double tolMm_, stepsPerMm_;
  int64_t drawn_ = 0;  // lines [0, drawn_) are drawn in full
  int64_t lifts_ = 0;
  int plannerCap_ = -1;  // the most blocks free at Idle (Bf:)
  double wco_[2] = {0, 0};
};

}  // namespace penrelief::viewer
