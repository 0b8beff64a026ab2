#include "viewer/device_follow.h"

#include <algorithm>
#include <cmath>

#include "core/segment.h"
#include "simulator/machine_config.h"

namespace penrelief::viewer {

DeviceFollower::DeviceFollower(const drivers::GcodeJob& job, const machine::MachineProfile& machine)
    : job_(job),
      area_(sim::ConfigFromMachine(machine)),
      tolMm_(std::max(0.05, 2 / machine.stepsPerMm)),
      stepsPerMm_(machine.stepsPerMm) {}

void DeviceFollower::Line(int64_t k, double toX, double toY, std::vector<ViewMove>& out) {
  const drivers::JobLine& line = job_.lines[static_cast<size_t>(k)];
  if (!line.makesBlock) return;
  const drivers::JobState before = drivers::StateBefore(job_, k);
  // The machine moves between whole steps, as the firmware's planner rounds them.
  auto step = [&](double mm) { return std::round(mm * stepsPerMm_) / stepsPerMm_; };
  ViewMove m;
  sim::MachineToAreaMm(area_, step(before.x + wco_[0]), step(before.y + wco_[1]), m.x0, m.y0);
  sim::MachineToAreaMm(area_, step(toX + wco_[0]), step(toY + wco_[1]), m.x1, m.y1);
  m.ink = before.penDown && line.after.penDown;
  out.push_back(m);
}

void DeviceFollower::Update(FeedStatus& s, std::vector<ViewMove>& out) {
  const int64_t total = static_cast<int64_t>(job_.lines.size());
  const DeviceReport& r = s.report;
  if (s.hasReport && r.hasWco) wco_[0] = r.wco[0], wco_[1] = r.wco[1];
  const int64_t done = s.finished ? total : std::clamp<int64_t>(s.linesDone, 0, total);
  for (; drawn_ < done; ++drawn_) {
    const drivers::JobLine& line = job_.lines[static_cast<size_t>(drawn_)];
    Line(drawn_, line.after.x, line.after.y, out);
    if (line.isPen && drivers::StateBefore(job_, drawn_).penDown && !line.after.penDown) ++lifts_;
  }
  drivers::JobState at = drivers::StateBefore(job_, drawn_);
  double px = at.x + wco_[0], py = at.y + wco_[1];
  if (s.hasReport && r.hasPosition && drawn_ < total && !s.finished) {
    // The current line as far as the reported position, where it lies on it.
    const drivers::JobLine& line = job_.lines[static_cast<size_t>(drawn_)];
    const double wx = r.mpos[0] - wco_[0], wy = r.mpos[1] - wco_[1];
    double t = 0;
    if (line.makesBlock && line.after.motion < 2 &&
        SegmentDistance(wx, wy, at.x, at.y, line.after.x, line.after.y, &t) <= tolMm_ && t > 0) {
      const double x = at.x + t * (line.after.x - at.x), y = at.y + t * (line.after.y - at.y);
      // Only ink: inking twice changes nothing, but travel is drawn translucent.
      if (at.penDown && line.after.penDown) Line(drawn_, x, y, out);
    }
    px = r.mpos[0], py = r.mpos[1];
  }
  sim::MachineToAreaMm(area_, px, py, s.penX, s.penY);
  s.hasMachine = true;
  s.penDown = drawn_ < total ? at.penDown : drivers::StateBefore(job_, total).penDown;
  s.dwelling = drawn_ < total && !s.finished &&
               job_.lines[static_cast<size_t>(drawn_)].text.rfind("G4", 0) == 0;
  s.penLifts = lifts_;
  if (s.hasReport) {
    s.state = r.state;
    if (r.blocksFree >= 0 && r.state == "Idle") plannerCap_ = std::max(plannerCap_, r.blocksFree);
    s.plannerUsed = r.blocksFree >= 0 && plannerCap_ > 0 ? plannerCap_ - r.blocksFree : -1;
    s.plannerBlocks = s.plannerUsed >= 0 ? plannerCap_ : -1;
  }
}

}  // namespace penrelief::viewer
