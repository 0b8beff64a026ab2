// What a plot shows a viewer, passed from the thread that runs the plot to the
// thread that draws it: the machine's moves (ink and pen-up travel, area
// millimetres) and the latest status. The plot side only appends and copies
// small values under a lock; all drawing work happens on the viewer's side.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "simulator/simulator.h"

namespace penrelief::viewer {

// One straight move of the pen, area mm (top-left origin, y down).
struct ViewMove {
  double x0, y0, x1, y1;
  bool ink;
};

// A GRBL status report as the device sent it ('?').
struct DeviceReport {
  std::string state;
  bool hasPosition = false;
  double mpos[3] = {0, 0, 0};
  bool hasWco = false;
  double wco[3] = {0, 0, 0};
  int blocksFree = -1, bytesFree = -1;
};

struct FeedStatus {
  // The stream (job lines; seconds on the link's clock).
  int64_t linesAcked = 0, linesDone = 0, linesTotal = 0;
  double elapsedS = 0, etaS = 0;
  // The machine: the simulator's own state, or the device's reports.
  bool hasMachine = false;
  std::string state;
  double penX = 0, penY = 0;  // area mm
  bool penDown = false, dwelling = false;
  int64_t penLifts = 0;
  int plannerUsed = -1, plannerBlocks = -1;  // -1: not known
  bool hasReport = false;                    // a device report came
  DeviceReport report;                       // the latest
  // The end: the plot thread returned (stopMessage empty when it finished).
  bool ended = false, finished = false, aborted = false;
  std::string stopMessage;
};

struct FeedBatch {
  std::vector<ViewMove> moves;  // since the previous Take
  FeedStatus status;
};

// Thread-safe: any number of producers, one consumer.
class PlotFeed {
 public:
  void AddMoves(const std::vector<ViewMove>& moves);
  // Runs `edit` on the status under the lock.
  template <class F>
  void Update(F&& edit) {
    std::lock_guard<std::mutex> lock(mutex_);
    edit(status_);
  }
  // Moves since the last Take, and the status now.
  FeedBatch Take();

 private:
  std::mutex mutex_;
  std::vector<ViewMove> moves_;
  FeedStatus status_;
};

// Watches a simulator for a PlotFeed. Moved and PenChanged run on the
// simulator's thread and only buffer; Publish (same thread) hands the buffer
// and the machine's state to the feed, at most every `everyS` of wall time
// unless forced.
class SimFeeder final : public sim::SimObserver {
 public:
  SimFeeder(const sim::SimConfig& config, PlotFeed& feed, double everyS = 0.004);
  void Moved(double x0, double y0, double x1, double y1, bool inked) override;
  void Publish(const sim::Simulator& sim, bool force = false);

 private:
  sim::SimConfig config_;
  PlotFeed& feed_;
  double everyS_, lastPublish_ = -1;
  std::vector<ViewMove> pending_;
};

}  // namespace penrelief::viewer
