// Which motion inks the paper, shared by the estimate and the simulator so
// both count the same way. A servo pen is down between the HAL's SetPen calls;
// a Z pen is down while z <= zPenDownMm, but only after z has once been above
// it (the start counts as up). Distances are in the xy plane.
#pragma once

#include <cmath>

namespace penrelief::fw {

class PenTracker {
 public:
  PenTracker(bool zPen, double zPenDownMm) : zPen_(zPen), zDownMm_(zPenDownMm) {}

  void SetServo(bool down) {
    if (zPen_) return;
    if (down_ && !down) ++lifts_;
    down_ = down;
  }
  // The axes moved in a straight line to `mm`; returns whether that line inked.
  bool MoveTo(const double mm[3]) {
    bool inked = down_;
    if (zPen_) {
      bool below = mm[2] <= zDownMm_ + 1e-9;
      bool wasDown = down_;
      if (!below) above_ = true;
      down_ = below && above_;
      inked = wasDown && down_;
      if (wasDown && !down_) ++lifts_;
    }
    double d = std::hypot(mm[0] - last_[0], mm[1] - last_[1]);
    (inked ? downMm_ : upMm_) += d;
    for (int i = 0; i < 3; ++i) last_[i] = mm[i];
    return inked;
  }
  // Homing or a reset moved the axes without drawing.
  void Jump(const double mm[3]) {
    for (int i = 0; i < 3; ++i) last_[i] = mm[i];
  }

  double DownMm() const { return downMm_; }
  double UpMm() const { return upMm_; }
  long long Lifts() const { return lifts_; }
  const double* Last() const { return last_; }

 private:
  bool zPen_;
  double zDownMm_;
  bool down_ = false, above_ = false;
  double last_[3] = {0, 0, 0};
  double downMm_ = 0, upMm_ = 0;
  long long lifts_ = 0;
};

}  // namespace penrelief::fw
