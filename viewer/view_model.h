// The viewer's side of a plot: the ink canvas (the simulator's own ink model,
// so the window shows the paper the headless PNG shows), kept as a pyramid of
// halved levels with dirty tiles for a texture's mipmaps; the pen-up travel;
// the latest status. GL-free: the window only uploads and draws what it holds.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "simulator/ink.h"
#include "viewer/plot_feed.h"

namespace penrelief::viewer {

// Level 0 is the canvas; level k is max(1, size >> k), each pixel the mean of
// the 2 x 2 (3 at an odd edge) pixels under it, down to 1 x 1, as GL mipmaps.
class InkPyramid {
 public:
  static constexpr int kTile = 64;  // level-0 pixels per dirty tile side

  InkPyramid(int width, int height);
  int Levels() const { return static_cast<int>(levels_.size()); }
  int Width(int level) const { return widths_[static_cast<size_t>(level)]; }
  int Height(int level) const { return heights_[static_cast<size_t>(level)]; }
  const uint8_t* Pixels(int level) const { return levels_[static_cast<size_t>(level)].data(); }
  uint8_t* Canvas() { return levels_[0].data(); }
  // Level 0 changed inside `r`.
  void Touch(const sim::PixelRect& r);
  // Brings the upper levels up to date and calls `changed` for every changed
  // rectangle of every level (level 0 first); then nothing is dirty.
  void Settle(const std::function<void(int level, const sim::PixelRect& r)>& changed);

 private:
  void Reduce(int level, const sim::PixelRect& r);
  std::vector<std::vector<uint8_t>> levels_;
  std::vector<int> widths_, heights_;
  int tilesX_, tilesY_;
  std::vector<uint8_t> dirty_;
  bool anyDirty_ = false;
};

class ViewModel {
 public:
  explicit ViewModel(const sim::SimConfig& config);

  // Takes a batch from the feed (its moves wait in a queue).
  void Add(FeedBatch&& batch);
  // Adds moves made on this side (a device followed from its reports).
  void AddMoves(const std::vector<ViewMove>& moves);
  // Inks and records queued moves until `budgetS` of wall time is spent
  // (< 0: all of them); true when none is left.
  bool Apply(double budgetS);
  bool Drained() const { return next_ >= queue_.size(); }

  InkPyramid& Ink() { return ink_; }
  const sim::CanvasGeometry& Geometry() const { return geometry_; }
  const sim::SimConfig& Config() const { return config_; }
  // Pen-up moves, area mm, consecutive collinear ones joined: x0 y0 x1 y1 ...
  const std::vector<float>& Travel() const { return travel_; }
  const FeedStatus& Status() const { return status_; }
  FeedStatus& MutableStatus() { return status_; }

 private:
  void AddTravel(const ViewMove& m);
  sim::SimConfig config_;
  sim::CanvasGeometry geometry_;
  InkPyramid ink_;
  std::vector<ViewMove> queue_;
  size_t next_ = 0;
  std::vector<float> travel_;
  FeedStatus status_;
};

}  // namespace penrelief::viewer
