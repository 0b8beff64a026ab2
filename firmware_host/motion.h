// The motion planner and executor, after GRBL 1.1's planner.c: a ring of
// line blocks with trapezoidal speed profiles, per-axis rate and acceleration
// limits, junction-deviation cornering and look-ahead replanning (a reverse
// pass from the newest block, a forward pass from the moving one). The
// executor integrates the profile in continuous time: positions, not step
// pulses, with block ends on whole steps.
#pragma once

#include "firmware_host/settings.h"
#include "firmware_host/status.h"

namespace penrelief::fw {

class Hal;

class Motion {
 public:
  static constexpr int kMaxBlocks = 64;

  void Configure(const Settings& settings, Hal* hal);
  // New rates and accelerations for blocks queued from now on ($N=value).
  void UpdateSettings(const Settings& settings) { settings_ = settings; }
  // Queues a straight move to `target` (machine mm) at `feedMmMin` (G1) or the
  // axes' maximum rate (G0) and replans. False when the ring is full. A move
  // shorter than one step on every axis is dropped, as GRBL drops it.
  bool Push(const double target[3], double feedMmMin, bool rapid, bool noFeedOverride = false);
  // GRBL's feed and rapid overrides (percent): every queued block's nominal
  // speed is recomputed and the look-ahead replanned.
  void SetOverrides(int feedPercent, int rapidPercent);
  // Step timer: integrates `seconds` of motion, calling Hal::AxesMoved.
  void Advance(double seconds);
  // Seconds until the moving block ends (a huge number when nothing moves).
  double NextEventIn() const;

  // Feed hold: decelerate to a stop along the path; Resume continues.
  void Hold();
  void Resume();
  // Soft reset: drop every block and stop where the axes are.
  void Stop();
  // Homing and start-up: the axes are at `mm` (nothing queued).
  void SetPosition(const double mm[3]);

  // No block left and GRBL's $1 stop delay (st_go_idle) over.
  bool Empty() const { return count_ == 0 && stopDelayLeft_ <= 0; }
  // Seconds spent in $1 stop delays so far.
  double StopDelaySeconds() const { return stopDelayTotal_; }
  bool Full() const { return count_ >= capacity_; }
  bool Holding() const { return hold_; }
  bool HoldComplete() const { return hold_ && (count_ == 0 || speed_ <= 0); }
  int BlocksFree() const { return capacity_ - count_; }
  double SpeedMmS() const { return count_ ? speed_ : 0; }
  const double* Position() const { return position_; }
  // The last queued target (where the axes go once the ring drains).
  const double* PlannedPosition() const { return planned_; }

 private:
  struct Block {
    double start[3];
    double target[3];
    double unit[3];
    double mm;
    double accel;       // mm/s^2 along the line, every axis within its limit
    double programmed;  // mm/s as programmed (rapids: the axes' rate)
    double rapidRate;   // mm/s, the axes' rate along the line
    bool rapid, noFeedOverride;
    double junctionSqr;  // the junction-deviation limit with the previous block
    double nominalSqr;   // (mm/s)^2, the programmed rate within the axes' rates
    double maxEntrySqr;  // junction limit with the previous block
    double entrySqr;     // planned entry speed squared
  };

  Block& At(int k) { return ring_[(tail_ + k) % kMaxBlocks]; }
  const Block& At(int k) const { return ring_[(tail_ + k) % kMaxBlocks]; }
  void Replan();
  double Nominal(const Block& b) const;
  double ExitSqr() const { return count_ > 1 ? At(1).entrySqr : 0.0; }
  // Integrates up to `dt` in the moving block; returns the time used.
  double Integrate(const Block& b, double exitSqr, double& done, double& speed, double dt) const;
  void Report();

  Settings settings_;
  Hal* hal_ = nullptr;
  Block ring_[kMaxBlocks];
  int capacity_ = 15;
  int tail_ = 0, count_ = 0;
  double position_[3] = {0, 0, 0};  // where the axes are
  double planned_[3] = {0, 0, 0};   // the end of the newest block
  double done_ = 0;                 // mm along the moving block
  double speed_ = 0;                // mm/s
  double prevUnit_[3] = {0, 0, 0};
  double prevNominalSqr_ = 0;
  bool hold_ = false;
  int feedOverride_ = 100, rapidOverride_ = 100;
  double stopDelayLeft_ = 0, stopDelayTotal_ = 0;
};

}  // namespace penrelief::fw
