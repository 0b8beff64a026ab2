#include "viewer/view_model.h"

#include <algorithm>
#include <cmath>

#include "core/timer.h"

namespace penrelief::viewer {

InkPyramid::InkPyramid(int width, int height) {
  int w = width, h = height;
  for (;;) {
    widths_.push_back(w);
    heights_.push_back(h);
    levels_.emplace_back(static_cast<size_t>(w) * h, 255);
    if (w == 1 && h == 1) break;
    w = std::max(1, w / 2), h = std::max(1, h / 2);
  }
  tilesX_ = (width + kTile - 1) / kTile;
  tilesY_ = (height + kTile - 1) / kTile;
  dirty_.assign(static_cast<size_t>(tilesX_) * tilesY_, 0);
}

void InkPyramid::Touch(const sim::PixelRect& r) {
  if (r.Empty()) return;
  const int tx0 = std::max(0, r.x0 / kTile), tx1 = std::min(tilesX_ - 1, (r.x1 - 1) / kTile);
  const int ty0 = std::max(0, r.y0 / kTile), ty1 = std::min(tilesY_ - 1, (r.y1 - 1) / kTile);
  for (int ty = ty0; ty <= ty1; ++ty)
    for (int tx = tx0; tx <= tx1; ++tx) dirty_[static_cast<size_t>(ty) * tilesX_ + tx] = 1;
  anyDirty_ = true;
}

// Recomputes `r` (in level `level`'s pixels) from the level below.
void InkPyramid::Reduce(int level, const sim::PixelRect& r) {
  const size_t k = static_cast<size_t>(level);
  const int sw = widths_[k - 1], sh = heights_[k - 1], w = widths_[k], h = heights_[k];
  const uint8_t* src = levels_[k - 1].data();
  uint8_t* dst = levels_[k].data();
  for (int y = r.y0; y < r.y1; ++y) {
    const int sy0 = std::min(2 * y, sh - 1),
              sy1 = y == h - 1 ? sh - 1 : std::min(2 * y + 1, sh - 1);
    for (int x = r.x0; x < r.x1; ++x) {
      const int sx0 = std::min(2 * x, sw - 1),
                sx1 = x == w - 1 ? sw - 1 : std::min(2 * x + 1, sw - 1);
      int sum = 0, n = 0;
      for (int sy = sy0; sy <= sy1; ++sy)
        for (int sx = sx0; sx <= sx1; ++sx) sum += src[static_cast<size_t>(sy) * sw + sx], ++n;
      dst[static_cast<size_t>(y) * w + x] = static_cast<uint8_t>((sum + n / 2) / n);
    }
  }
}

void InkPyramid::Settle(const std::function<void(int, const sim::PixelRect&)>& changed) {
  if (!anyDirty_) return;
  for (int ty = 0; ty < tilesY_; ++ty)
    for (int tx = 0; tx < tilesX_; ++tx) {
      uint8_t& d = dirty_[static_cast<size_t>(ty) * tilesX_ + tx];
      if (!d) continue;
      d = 0;
      sim::PixelRect r{tx * kTile, ty * kTile, std::min(widths_[0], (tx + 1) * kTile),
                       std::min(heights_[0], (ty + 1) * kTile)};
      changed(0, r);
      for (int level = 1; level < Levels(); ++level) {
        const int w = widths_[static_cast<size_t>(level)], h = heights_[static_cast<size_t>(level)];
        // The pixels of this level that read any pixel of r below (an odd edge reads 3).
        sim::PixelRect up{r.x0 / 2, r.y0 / 2, std::min(w, (r.x1 + 1) / 2),
                          std::min(h, (r.y1 + 1) / 2)};
        up.x0 = std::min(up.x0, w - 1), up.y0 = std::min(up.y0, h - 1);
        up.x1 = std::max(up.x1, up.x0 + 1), up.y1 = std::max(up.y1, up.y0 + 1);
        Reduce(level, up);
        changed(level, up);
        r = up;
      }
    }
  anyDirty_ = false;
}

ViewModel::ViewModel(const sim::SimConfig& config)
    : config_(config), geometry_(sim::CanvasFor(config)), ink_(geometry_.width, geometry_.height) {}

void ViewModel::Add(FeedBatch&& batch) {
  AddMoves(batch.moves);
  status_ = std::move(batch.status);
}

void ViewModel::AddMoves(const std::vector<ViewMove>& moves) {
  if (next_ > 0 && next_ == queue_.size()) queue_.clear(), next_ = 0;
  queue_.insert(queue_.end(), moves.begin(), moves.end());
}

void ViewModel::AddTravel(const ViewMove& m) {
  const size_t n = travel_.size();
  const float x0 = static_cast<float>(m.x0), y0 = static_cast<float>(m.y0);
  const float x1 = static_cast<float>(m.x1), y1 = static_cast<float>(m.y1);
  if (n >= 4 && travel_[n - 2] == x0 && travel_[n - 1] == y0) {
    // Joins a move that continues the last one in the same direction.
    const float ax = travel_[n - 2] - travel_[n - 4], ay = travel_[n - 1] - travel_[n - 3];
    const float bx = x1 - x0, by = y1 - y0;
    const float cross = ax * by - ay * bx, dot = ax * bx + ay * by;
    if (std::fabs(cross) <= 1e-4f * std::hypot(ax + bx, ay + by) && dot >= 0) {
      travel_[n - 2] = x1, travel_[n - 1] = y1;
      return;
    }
  }
  travel_.insert(travel_.end(), {x0, y0, x1, y1});
}

bool ViewModel::Apply(double budgetS) {
  const double until = SteadySeconds() + budgetS;
  int sinceCheck = 0;
  while (next_ < queue_.size()) {
    const ViewMove& m = queue_[next_++];
    if (m.ink) {
      ink_.Touch(sim::InkSegment(ink_.Canvas(), geometry_.width, geometry_.height,
                                 geometry_.pxPerMm, config_.penWidthMm, m.x0, m.y0, m.x1, m.y1));
    } else {
      AddTravel(m);
    }
    if (budgetS >= 0 && ++sinceCheck >= 256) {
      sinceCheck = 0;
      if (SteadySeconds() > until) break;
    }
  }
  if (next_ == queue_.size()) queue_.clear(), next_ = 0;
  return queue_.empty();
}

}  // namespace penrelief::viewer
