#include "firmware_host/motion.h"

#include <cmath>

#include "firmware_host/hal.h"

namespace penrelief::fw {
namespace {

constexpr double kHuge = 1e30;
constexpr double kMinJunctionSpeedSqr = 0;  // GRBL's MINIMUM_JUNCTION_SPEED
constexpr double kMinFeedMmS = 1.0 / 60;    // GRBL's MINIMUM_FEED_RATE, 1 mm/min

// GRBL's limit_value_by_axis_maximum: the largest value along `unit` whose
// per-axis components stay within `max`.
double LimitByAxes(const double max[3], const double unit[3]) {
  double limit = kHuge;
  for (int i = 0; i < 3; ++i)
    if (unit[i] != 0) limit = std::fmin(limit, std::fabs(max[i] / unit[i]));
  return limit;
}

}  // namespace

void Motion::Configure(const Settings& settings, Hal* hal) {
  settings_ = settings;
  hal_ = hal;
  int blocks = settings.plannerBlocks;
  if (blocks < 2) blocks = 2;
  if (blocks > kMaxBlocks) blocks = kMaxBlocks;
  capacity_ = blocks - 1;
  Stop();
}

void Motion::Stop() {
  count_ = 0;
  stopDelayLeft_ = 0;
  done_ = speed_ = 0;
  hold_ = false;
  prevNominalSqr_ = 0;
  for (int i = 0; i < 3; ++i) {
    planned_[i] = position_[i];
    prevUnit_[i] = 0;
  }
}

void Motion::SetPosition(const double mm[3]) {
  for (int i = 0; i < 3; ++i) position_[i] = mm[i];
  Stop();
}

// GRBL's plan_compute_profile_nominal_speed: the override, within the axes'
// rate, and never under MINIMUM_FEED_RATE.
double Motion::Nominal(const Block& b) const {
  double rate = b.programmed;
  if (b.rapid) {
    rate *= 0.01 * rapidOverride_;
  } else {
    if (!b.noFeedOverride) rate *= 0.01 * feedOverride_;
    rate = std::fmin(rate, b.rapidRate);
  }
  return std::fmax(rate, kMinFeedMmS);
}

void Motion::SetOverrides(int feedPercent, int rapidPercent) {
  feedOverride_ = feedPercent;
  rapidOverride_ = rapidPercent;
  double prev = 0;
  for (int k = 0; k < count_; ++k) {
    Block& b = At(k);
    double rate = Nominal(b);
    b.nominalSqr = rate * rate;
    if (k > 0) b.maxEntrySqr = std::fmin(b.junctionSqr, std::fmin(b.nominalSqr, prev));
    prev = b.nominalSqr;
  }
  if (count_ > 0) prevNominalSqr_ = prev;
  Replan();
}

bool Motion::Push(const double target[3], double feedMmMin, bool rapid, bool noFeedOverride) {
  if (Full()) return false;
  Block b;
  double delta[3], lengthSqr = 0;
  bool moved = false;  // any axis makes a step (no sum: steps past a long's range exist)
  for (int i = 0; i < 3; ++i) {
    double spm = settings_.stepsPerMm[i];
    if (!(spm > 0)) {  // $10N=0: the axis has no steps to make (GRBL would divide by zero)
      b.start[i] = b.target[i] = planned_[i];
      delta[i] = 0;
      continue;
    }
    double fromSteps = std::round(planned_[i] * spm);
    double toSteps = std::round(target[i] * spm);
    moved = moved || toSteps != fromSteps;
    b.start[i] = fromSteps / spm;
    b.target[i] = toSteps / spm;
    delta[i] = b.target[i] - b.start[i];
    lengthSqr += delta[i] * delta[i];
  }
  if (!moved) return true;  // GRBL: a block of zero steps is empty
  b.mm = std::sqrt(lengthSqr);
  for (int i = 0; i < 3; ++i) b.unit[i] = delta[i] / b.mm;
  double maxRate[3];
  for (int i = 0; i < 3; ++i) maxRate[i] = settings_.maxRateMmMin[i] / 60.0;
  b.accel = LimitByAxes(settings_.accelMmS2, b.unit);
  double rapidRate = LimitByAxes(maxRate, b.unit);
  b.rapidRate = rapidRate;
  b.programmed = rapid ? rapidRate : feedMmMin / 60.0;
  b.rapid = rapid;
  b.noFeedOverride = noFeedOverride;
  double rate = Nominal(b);
  b.nominalSqr = rate * rate;
  // $12N=0 or $11N=0 on a moving axis: no speed can be reached, so the block
  // never starts (GRBL would sit on it for ever); like $10N=0, it stays put.
  if (!(b.accel > 0) || !(b.nominalSqr > 0)) return true;

  // GRBL's junction deviation: the largest speed at which a circle of
  // deviation junctionDeviationMm tangent to both lines is taken at the
  // junction's acceleration.
  double junctionSqr = 0;
  if (count_ == 0) {
    junctionSqr = 0;  // starting from rest
  } else {
    double cosTheta = 0;
    for (int i = 0; i < 3; ++i) cosTheta -= prevUnit_[i] * b.unit[i];
    if (cosTheta > 0.999999) {
      junctionSqr = kMinJunctionSpeedSqr;  // a reversal
    } else if (cosTheta < -0.999999) {
      junctionSqr = kHuge;  // straight on
    } else {
      double ju[3], norm = 0;
      for (int i = 0; i < 3; ++i) {
        ju[i] = b.unit[i] - prevUnit_[i];
        norm += ju[i] * ju[i];
      }
      norm = std::sqrt(norm);
      for (int i = 0; i < 3; ++i) ju[i] /= norm;
      double junctionAccel = LimitByAxes(settings_.accelMmS2, ju);
      double sinHalf = std::sqrt(0.5 * (1.0 - cosTheta));
      junctionSqr = std::fmax(kMinJunctionSpeedSqr, junctionAccel * settings_.junctionDeviationMm *
                                                        sinHalf / (1.0 - sinHalf));
    }
  }
  b.junctionSqr = junctionSqr;
  b.maxEntrySqr = std::fmin(junctionSqr, std::fmin(b.nominalSqr, prevNominalSqr_));
  if (count_ == 0) b.maxEntrySqr = 0;
  b.entrySqr = 0;
  ring_[(tail_ + count_) % kMaxBlocks] = b;
  if (count_ == 0) done_ = speed_ = 0;
  ++count_;
  for (int i = 0; i < 3; ++i) {
    planned_[i] = b.target[i];
    prevUnit_[i] = b.unit[i];
  }
  prevNominalSqr_ = b.nominalSqr;
  Replan();
  return true;
}

// GRBL's planner_recalculate, over the whole ring: the newest block ends at
// rest; the reverse pass lowers entries to what each block can brake from,
// the forward pass to what the moving block (at its current speed and with
// its remaining length) can reach.
void Motion::Replan() {
  if (count_ < 2) return;
  Block& last = At(count_ - 1);
  last.entrySqr = std::fmin(last.maxEntrySqr, 2 * last.accel * last.mm);
  for (int k = count_ - 2; k >= 1; --k) {
    Block& b = At(k);
    b.entrySqr = std::fmin(b.maxEntrySqr, At(k + 1).entrySqr + 2 * b.accel * b.mm);
  }
  double prevEntrySqr = speed_ * speed_;
  double prevLength = At(0).mm - done_;
  double prevAccel = At(0).accel;
  for (int k = 1; k < count_; ++k) {
    Block& b = At(k);
    b.entrySqr = std::fmin(b.entrySqr, prevEntrySqr + 2 * prevAccel * prevLength);
    prevEntrySqr = b.entrySqr;
    prevLength = b.mm;
    prevAccel = b.accel;
  }
}

namespace {

// What integrating one block needs of it: its length (mm), acceleration, nominal speed
// squared, and the exit speed squared the planner allows.
struct Ramp {
  double length, accel, nominalSqr, exitSqr;
};

// Integration within one time slice: distance along the block, speed, time used of dt.
struct Slice {
  double done, speed, used, dt;
};

// GRBL's ramp states within a block; kStopped ends the slice where the motion stops.
enum Phase { kAccel, kCruise, kDecel, kDecelToNominal, kStopped };

// Ends a phase inside the slice: `step` further, at `endSpeed`, after `t` seconds more.
void Reach(Slice& s, double step, double endSpeed, double t) {
  s.done += step;
  s.speed = endSpeed;
  s.used += t;
}

// Spends the rest of the slice at constant acceleration `a` (negative while braking).
void SpendRest(Slice& s, double a, double rest) {
  s.done += s.speed * rest + 0.5 * a * rest * rest;
  s.speed += a * rest;
  s.used = s.dt;
}

// The ramp state a slice starts in: braking under a hold or on the braking curve, down to
// a lowered nominal rate, accelerating below it, or cruising at it.
Phase StartPhase(const Ramp& r, const Slice& s, bool hold) {
  if (hold) return kDecel;
  const double a = r.accel, speed = s.speed;
  double curveSqr = r.exitSqr + 2 * a * (r.length - s.done);
  double nominal = std::sqrt(r.nominalSqr);
  if (speed * speed >= curveSqr * (1 - 1e-9)) return kDecel;
  // An override lowered the rate (GRBL's RAMP_DECEL_OVERRIDE).
  if (speed > nominal * (1 + 1e-9)) return kDecelToNominal;
  if (speed < nominal * (1 - 1e-12)) return kAccel;
  return kCruise;
}

// Accelerates until the nominal speed or the braking curve, whichever comes first.
Phase Accelerate(const Ramp& r, Slice& s) {
  const double a = r.accel, rest = s.dt - s.used;
  double curveSqr = r.exitSqr + 2 * a * (r.length - s.done);
  double toCurve = (curveSqr - s.speed * s.speed) / (4 * a);
  double toNominal = (r.nominalSqr - s.speed * s.speed) / (2 * a);
  double step = std::fmin(std::fmin(toCurve, toNominal), r.length - s.done);
  if (step < 0) step = 0;
  double endSpeed = std::sqrt(s.speed * s.speed + 2 * a * step);
  double t = (endSpeed - s.speed) / a;
  if (rest >= t) {
    Reach(s, step, endSpeed, t);
    return toNominal <= toCurve ? kCruise : kDecel;
  }
  SpendRest(s, a, rest);
  return kAccel;
}

// Decelerates down to a nominal rate an override lowered, then cruises.
Phase DecelerateToNominal(const Ramp& r, Slice& s) {
  const double a = r.accel, rest = s.dt - s.used;
  double toNominal = (s.speed * s.speed - r.nominalSqr) / (2 * a);
  double step = std::fmax(0.0, std::fmin(toNominal, r.length - s.done));
  double endSpeed = std::sqrt(std::fmax(0.0, s.speed * s.speed - 2 * a * step));
  double t = (s.speed - endSpeed) / a;
  if (rest >= t) {
    Reach(s, step, endSpeed, t);
    return kCruise;
  }
  SpendRest(s, -a, rest);
  return kDecelToNominal;
}

// Cruises to where braking to the exit speed must begin.
Phase Cruise(const Ramp& r, Slice& s) {
  if (s.speed <= 0) return kStopped;
  const double a = r.accel, rest = s.dt - s.used;
  double decelAt = r.length - (s.speed * s.speed - r.exitSqr) / (2 * a);
  double step = std::fmax(0.0, decelAt - s.done);
  double t = step / s.speed;
  if (rest >= t) {
    s.done += step;
    s.used += t;
    return kDecel;
  }
  s.done += s.speed * rest;
  s.used = s.dt;
  return kCruise;
}

// Brakes to the block's end or, under a hold, to a stop inside it.
Phase Decelerate(const Ramp& r, Slice& s, bool hold) {
  if (s.speed <= 0) {
    s.speed = 0;
    return kStopped;  // a hold is complete (or a degenerate stop)
  }
  const double a = r.accel, rest = s.dt - s.used;
  double left = r.length - s.done;
  double endSqr = s.speed * s.speed - 2 * a * left;
  if (endSqr >= 0 || !hold) {
    double endSpeed = std::sqrt(std::fmax(0.0, endSqr));
    double t = (s.speed - endSpeed) / a;
    if (rest >= t) {
      s.done = r.length;
      s.speed = endSpeed;
      s.used += t;
    } else {
      SpendRest(s, -a, rest);
    }
    return kDecel;
  }
  double t = s.speed / a;  // stops inside this block
  if (rest >= t) {
    s.done += 0.5 * s.speed * t;
    s.speed = 0;
    s.used += t;
    return kStopped;
  }
  SpendRest(s, -a, rest);
  return kDecel;
}

}  // namespace

// Steps the block's ramp state machine (GRBL's st_prep_buffer ramps) until the slice is
// used, the block ends or the motion stops.
double Motion::Integrate(const Block& b, double exitSqr, double& done, double& speed,
                         double dt) const {
  const Ramp r{b.mm, b.accel, b.nominalSqr, exitSqr};
  Slice s{done, speed, 0.0, dt};
  Phase phase = StartPhase(r, s, hold_);
  while (phase != kStopped && s.used < dt && s.done < r.length) {
    switch (phase) {
      case kAccel:
        phase = Accelerate(r, s);
        break;
      case kDecelToNominal:
        phase = DecelerateToNominal(r, s);
        break;
      case kCruise:
        phase = Cruise(r, s);
        break;
      default:
        phase = Decelerate(r, s, hold_);
        break;
    }
  }
  done = s.done;
  speed = s.speed;
  if (phase != kStopped && done > r.length) done = r.length;
  return s.used;
}

void Motion::Report() {
  if (count_) {
    const Block& b = At(0);
    for (int i = 0; i < 3; ++i) position_[i] = b.start[i] + b.unit[i] * done_;
  }
  if (hal_) hal_->AxesMoved(position_);
}

void Motion::Advance(double seconds) {
  double left = seconds;
  bool moved = false;
  while (left > 0 && (count_ > 0 || stopDelayLeft_ > 0)) {
    if (stopDelayLeft_ > 0) {  // GRBL's st_go_idle holds everything for $1 ms
      double used = std::fmin(left, stopDelayLeft_);
      stopDelayLeft_ -= used;
      stopDelayTotal_ += used;
      left -= used;
      if (stopDelayLeft_ < 1e-9) stopDelayLeft_ = 0;  // clock rounding at hours of virtual time
      continue;
    }
    Block& b = At(0);
    double used = Integrate(b, ExitSqr(), done_, speed_, left);
    left -= used;
    moved = true;
    if (done_ >= b.mm * (1 - 1e-12) || b.mm - done_ < 1e-9) {
      for (int i = 0; i < 3; ++i) position_[i] = b.target[i];
      if (hal_) hal_->AxesMoved(position_);
      moved = false;
      tail_ = (tail_ + 1) % kMaxBlocks;
      --count_;
      done_ = 0;
      if (count_ == 0) {
        speed_ = 0;
        if (settings_.stepIdleDelayMs != 255) stopDelayLeft_ = settings_.stepIdleDelayMs / 1000.0;
      } else if (!hold_) {
        speed_ = std::fmin(speed_, std::sqrt(At(0).entrySqr));
        Replan();
      }
    } else if (used <= 0 || (hold_ && speed_ <= 0)) {
      break;
    }
  }
  if (moved) Report();
}

double Motion::NextEventIn() const {
  if (stopDelayLeft_ > 0) return stopDelayLeft_;
  if (count_ == 0 || (hold_ && speed_ <= 0)) return kHuge;
  double done = done_, speed = speed_;
  double t = Integrate(At(0), ExitSqr(), done, speed, kHuge);
  return t >= kHuge ? kHuge : t;
}

void Motion::Hold() {
  hold_ = true;
}

void Motion::Resume() {
  if (!hold_) return;
  hold_ = false;
  Replan();
}

}  // namespace penrelief::fw
