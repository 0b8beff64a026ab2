#include "viewer/plot_feed.h"

#include "core/timer.h"

namespace penrelief::viewer {

void PlotFeed::AddMoves(const std::vector<ViewMove>& moves) {
  std::lock_guard<std::mutex> lock(mutex_);
  moves_.insert(moves_.end(), moves.begin(), moves.end());
}

FeedBatch PlotFeed::Take() {
  FeedBatch b;
  std::lock_guard<std::mutex> lock(mutex_);
  b.moves.swap(moves_);
  b.status = status_;
  return b;
}

SimFeeder::SimFeeder(const sim::SimConfig& config, PlotFeed& feed, double everyS)
    : config_(config), feed_(feed), everyS_(everyS) {}

void SimFeeder::Moved(double x0, double y0, double x1, double y1, bool inked) {
  double ax, ay, bx, by;
  sim::MachineToAreaMm(config_, x0, y0, ax, ay);
  sim::MachineToAreaMm(config_, x1, y1, bx, by);
  if (ax == bx && ay == by && !inked) return;  // a pen or z move: nothing to draw
  pending_.push_back({ax, ay, bx, by, inked});
}

void SimFeeder::Publish(const sim::Simulator& sim, bool force) {
  const double now = SteadySeconds();
  if (!force && now - lastPublish_ < everyS_) return;
  lastPublish_ = now;
  const sim::MachineSample m = sim.Sample();
  double px, py;
  sim::MachineToAreaMm(config_, m.mm[0], m.mm[1], px, py);
  feed_.AddMoves(pending_);
  pending_.clear();
  feed_.Update([&](FeedStatus& s) {
    s.hasMachine = true;
    s.state = m.state;
    s.penX = px, s.penY = py;
    s.penDown = m.penDown;
    s.dwelling = m.dwelling;
    s.penLifts = m.penLifts;
    s.plannerUsed = m.plannerUsed;
    s.plannerBlocks = m.plannerBlocks;
  });
}

}  // namespace penrelief::viewer
