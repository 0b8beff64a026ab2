// The firmware's executor (GRBL 1.1's gc_execute_line after the checks, and
// motion_control.c): a checked line's stages in GRBL's order, soft limits,
// mc_line and mc_arc's segments.
#include <cmath>
#include <numbers>

#include "firmware_host/firmware.h"

namespace penrelief::fw {
namespace {

constexpr double kArcAngularEpsilon = 5e-7;  // GRBL's ARC_ANGULAR_TRAVEL_EPSILON
constexpr int kArcCorrection = 12;           // GRBL's N_ARC_CORRECTION

}  // namespace

void Firmware::ExecuteLine() {
  if (criticalAlarm_) return;
  const bool jog = lineLength_ >= 3 && line_[0] == '$' && line_[1] == 'J' && line_[2] == '=';
  if (line_[0] == '$' && !jog) {
    Status s = ExecuteSystemLine();
    if (stage_ == Stage::kNone) {
      Finish(s);
    } else {
      Continue();
    }
    if (announceSleep_) Write("[MSG:Sleeping]\r\n");
    announceSleep_ = false;
    return;
  }
  if (jog) {
    // GRBL: $J= runs only idle or jogging.
    bool ok = !alarm_ && !checkMode_ && stage_ == Stage::kNone &&
              (jogging_ || (motion_.Empty() && !motion_.Holding()));
    if (!ok) {
      Finish(Status::kIdleError);
      return;
    }
  } else if (alarm_ || sleeping_) {
    Finish(Status::kSystemGcLock);
    return;
  }
  Status s = ParseGcodeLine(line_, lineLength_, modal_, coords_, &block_);
  if (s != Status::kOk) {
    Finish(s);
    return;
  }
  if (block_.jog) {
    if (settings_.softLimits && !InsideTravel(block_.target)) {
      Finish(Status::kTravelExceeded);
      return;
    }
    if (motion_.Full()) {
      stage_ = Stage::kMove;  // waits for room like any move
    } else {
      motion_.Push(block_.target, block_.jogFeedMmMin, false, true);
      jogging_ = !motion_.Empty();
      modal_ = block_.next;
      Finish(Status::kOk);
    }
    return;
  }
  stage_ = Stage::kSyncPen;
  Continue();
}

void Firmware::ApplyPen(bool down) {
  if (settings_.zPen) return;
  if (down != penDown_) {
    penDown_ = down;
    hal_->SetPen(down, modal_.spindleS);
  }
}

bool Firmware::InsideTravel(const double target[3]) const {
  for (int i = 0; i < 3; ++i) {
    double t = target[i] * settings_.axisSign[i];
    if (t < -1e-6 || t > settings_.maxTravelMm[i] + 1e-6) return false;
  }
  return true;
}

// GRBL's limits_soft_check: hold, then alarm 2 once stopped; the line's ok
// waits for the reset.
void Firmware::SoftLimitHit() {
  motion_.Hold();
  okOwed_ = true;
  stage_ = Stage::kSoftLimit;
}

// mc_line: soft limits, check mode, then the planner (false: no room yet).
bool Firmware::PlanLine(const double target[3], double feedMmMin, bool rapid) {
  if (settings_.softLimits && !InsideTravel(target)) {
    SoftLimitHit();
    return true;
  }
  if (checkMode_) return true;
  if (motion_.Full()) return false;
  double feed = feedMmMin;
  if (!rapid && block_.next.inverseTime) {
    // G93: F is 1/min for the whole line; GRBL turns it into a rate per block.
    const double* from = motion_.PlannedPosition();
    double d = std::sqrt((target[0] - from[0]) * (target[0] - from[0]) +
                         (target[1] - from[1]) * (target[1] - from[1]) +
                         (target[2] - from[2]) * (target[2] - from[2]));
    feed = feedMmMin * d;
  }
  motion_.Push(target, feed, rapid);
  return true;
}

// GRBL's mc_arc set-up: the angle, the segment count from $12, the small-angle rotation.
void Firmware::StartArc() {
  ArcState& a = arc_;
  const GcodeBlock& b = block_;
  const ModalState& m = b.next;
  a.axis0 = m.plane == 0 ? 0 : (m.plane == 1 ? 2 : 1);
  a.axis1 = m.plane == 0 ? 1 : (m.plane == 1 ? 0 : 2);
  a.axisLinear = m.plane == 0 ? 2 : (m.plane == 1 ? 1 : 0);
  for (int i = 0; i < 3; ++i) {
    a.position[i] = modal_.position[i];
    a.target[i] = b.target[i];
  }
  a.offset[0] = b.arcOffset[a.axis0];
  a.offset[1] = b.arcOffset[a.axis1];
  a.center[0] = a.position[a.axis0] + a.offset[0];
  a.center[1] = a.position[a.axis1] + a.offset[1];
  a.r[0] = -a.offset[0];
  a.r[1] = -a.offset[1];
  double rt0 = a.target[a.axis0] - a.center[0], rt1 = a.target[a.axis1] - a.center[1];
  double angular = std::atan2(a.r[0] * rt1 - a.r[1] * rt0, a.r[0] * rt0 + a.r[1] * rt1);
  if (b.clockwise) {
    if (angular >= -kArcAngularEpsilon) angular -= 2 * std::numbers::pi;
  } else if (angular <= kArcAngularEpsilon) {
    angular += 2 * std::numbers::pi;
  }
  const double radius = b.arcRadius, tol = settings_.arcToleranceMm;
  double segments =
      std::floor(std::fabs(0.5 * angular * radius) / std::sqrt(tol * (2 * radius - tol)));
  if (!(segments <= 65535)) segments = 65535;  // GRBL counts segments in 16 bits
  a.segments = segments > 0 ? static_cast<int>(segments) : 0;
  a.feedMmMin = m.feedMmMin;
  if (a.segments > 0) {
    if (m.inverseTime) a.feedMmMin *= a.segments;
    a.thetaPerSegment = angular / a.segments;
    a.linearPerSegment = (a.target[a.axisLinear] - a.position[a.axisLinear]) / a.segments;
    a.cosT = 2.0 - a.thetaPerSegment * a.thetaPerSegment;
    a.sinT = a.thetaPerSegment * 0.16666667 * (a.cosT + 4.0);
    a.cosT *= 0.5;
  }
  a.next = 1;
  a.count = 0;
}

// Pushes arc segments while the planner has room; true once the last is in.
bool Firmware::PushArcSegments() {
  ArcState& a = arc_;
  while (a.next <= a.segments) {
    if (stage_ == Stage::kSoftLimit) return false;
    if (a.next == a.segments) {
      if (!PlanLine(a.target, a.feedMmMin, false)) return false;
      ++a.next;
      continue;
    }
    if (!checkMode_ && motion_.Full()) return false;
    double r0 = a.r[0], r1 = a.r[1];
    if (a.count < kArcCorrection) {
      double ri = r0 * a.sinT + r1 * a.cosT;
      r0 = r0 * a.cosT - r1 * a.sinT;
      r1 = ri;
      ++a.count;
    } else {
      double c = std::cos(a.next * a.thetaPerSegment), s = std::sin(a.next * a.thetaPerSegment);
      r0 = -a.offset[0] * c + a.offset[1] * s;
      r1 = -a.offset[0] * s - a.offset[1] * c;
      a.count = 0;
    }
    double p[3] = {a.position[0], a.position[1], a.position[2]};
    p[a.axis0] = a.center[0] + r0;
    p[a.axis1] = a.center[1] + r1;
    p[a.axisLinear] += a.linearPerSegment;
    if (!PlanLine(p, a.feedMmMin, false)) return false;
    a.r[0] = r0;
    a.r[1] = r1;
    for (int i = 0; i < 3; ++i) a.position[i] = p[i];
    ++a.next;
  }
  if (a.segments == 0 && a.next == 1) {
    if (!PlanLine(a.target, a.feedMmMin, false)) return false;
    a.next = 2;
  }
  return true;
}

// The stages of one line, in GRBL's execution order: pen (spindle sync),
// dwell (buffer sync), coordinate data and G28/G30, motion, program flow.
// Each stage's step returns false while it waits (for room, motion or time).
void Firmware::Continue() {
  while (stage_ != Stage::kNone && ContinueStage()) {
  }
}

bool Firmware::ContinueStage() {
  switch (stage_) {
    case Stage::kNone:
      return false;
    case Stage::kSyncPen:
      return StepSyncPen();
    case Stage::kSyncDwell:
      if (block_.nonModal == NonModal::kDwell && !checkMode_) {
        if (!motion_.Empty()) return false;
        deadline_ = hal_->NowSeconds() + block_.dwellSeconds;
        dwellTotal_ += block_.dwellSeconds;
        stage_ = Stage::kDwell;
      } else {
        homeStep_ = 0;
        stage_ = Stage::kHomeMoves;
      }
      return true;
    case Stage::kDwell:
      if (hal_->NowSeconds() < deadline_) return false;
      homeStep_ = 0;
      stage_ = Stage::kHomeMoves;
      return true;
    case Stage::kHomeMoves:
      return StepCoordinatesAndHome();
    case Stage::kMove:
      return StepMove();
    case Stage::kProbeEnd:
      return StepProbeEnd();
    case Stage::kSyncFlow:
      if (block_.flow == ProgramFlow::kRunning) {
        modal_ = block_.next;
        Finish(Status::kOk);
        return false;
      }
      if (!motion_.Empty()) return false;
      if (block_.flow == ProgramFlow::kPaused && !checkMode_) {
        stage_ = Stage::kPaused;  // M0: a feed hold until cycle start
        return false;
      }
      stage_ = Stage::kSyncEnd;
      return true;
    case Stage::kPaused:
      return false;
    case Stage::kSyncEnd:
      return StepProgramEnd();
    case Stage::kHoming:
      if (!motion_.Empty()) return false;
      alarm_ = false;
      for (int i = 0; i < 3; ++i) modal_.position[i] = motion_.Position()[i];
      Finish(Status::kOk);
      return false;
    case Stage::kSoftLimit:
      if (!motion_.HoldComplete()) return false;
      stage_ = Stage::kNone;
      RaiseAlarm(Alarm::kSoftLimit);
      ServiceAlarm();
      return false;
  }
  return false;
}

// Spindle sync: the pen moves once the planner is empty.
bool Firmware::StepSyncPen() {
  if (block_.penChange && !checkMode_) {
    if (!motion_.Empty()) return false;
    bool down = block_.next.spindleOn && block_.next.spindleS > settings_.servoThresholdS;
    modal_.spindleOn = block_.next.spindleOn;
    modal_.spindleS = block_.next.spindleS;
    ApplyPen(down);
  }
  stage_ = Stage::kSyncDwell;
  return true;
}

// Coordinate data, G28.1/G30.1, G92 and G28/G30's moves (gc_execute_line [19]).
bool Firmware::StepCoordinatesAndHome() {
  NonModal nm = block_.nonModal;
  bool syncs = nm == NonModal::kSetCoordData || nm == NonModal::kSetHome0 ||
               nm == NonModal::kSetHome1 || nm == NonModal::kSetOffset ||
               nm == NonModal::kResetOffset || block_.next.coordSelect != modal_.coordSelect;
  if (syncs && homeStep_ == 0 && !checkMode_ && !motion_.Empty()) return false;
  ApplyCoordData(block_, modal_, &coords_);
  if (nm == NonModal::kSetCoordData || nm == NonModal::kSetOffset || nm == NonModal::kResetOffset) {
    wcoCounter_ = 0;
  } else if (nm == NonModal::kGoHome0 || nm == NonModal::kGoHome1) {
    if (homeStep_ == 0 && block_.intermediate) {
      if (!PlanLine(block_.intermediateTarget, 0, true)) return false;
      if (stage_ == Stage::kSoftLimit) return true;
    }
    homeStep_ = 1;
    if (!PlanLine(block_.coordValues, 0, true)) return false;
    if (stage_ == Stage::kSoftLimit) return true;
  }
  if ((block_.next.coordSelect != modal_.coordSelect)) wcoCounter_ = 0;
  stage_ = Stage::kMove;
  if (block_.move &&
      (block_.next.motion == MotionMode::kCw || block_.next.motion == MotionMode::kCcw))
    StartArc();
  return true;
}

// The line's motion: a jog, a line, an arc's segments or a probe cycle.
bool Firmware::StepMove() {
  if (block_.jog) {
    if (motion_.Full()) return false;
    motion_.Push(block_.target, block_.jogFeedMmMin, false, true);
    jogging_ = true;
    modal_ = block_.next;
    Finish(Status::kOk);
    return false;
  }
  if (block_.move) {
    MotionMode mode = block_.next.motion;
    if (mode == MotionMode::kCw || mode == MotionMode::kCcw) {
      if (!PushArcSegments()) return false;
    } else if (mode == MotionMode::kSeek || mode == MotionMode::kLinear) {
      if (!PlanLine(block_.target, block_.next.feedMmMin, mode == MotionMode::kSeek)) return false;
    } else if (!checkMode_) {  // a probe cycle: alone in the planner, to its end
      if (!motion_.Empty()) return false;
      if (!PlanLine(block_.target, block_.next.feedMmMin, false)) return false;
      if (stage_ != Stage::kSoftLimit) stage_ = Stage::kProbeEnd;
      return true;
    }
    if (stage_ == Stage::kSoftLimit) return true;
  }
  stage_ = Stage::kSyncFlow;
  return true;
}

// The end of a probe cycle. No probe input on this machine: it never touches.
bool Firmware::StepProbeEnd() {
  if (!motion_.Empty()) return false;
  MotionMode mode = block_.next.motion;
  bool errorForm = mode == MotionMode::kProbeToward || mode == MotionMode::kProbeAway;
  if (errorForm) {
    RaiseAlarm(Alarm::kProbeFailContact);
    ServiceAlarm();
  } else {
    for (int i = 0; i < 3; ++i) probe_[i] = motion_.Position()[i];
  }
  ReportProbe();
  for (int i = 0; i < 3; ++i) block_.next.position[i] = motion_.Position()[i];
  stage_ = Stage::kSyncFlow;
  return true;
}

// M2/M30 (and M0 after its cycle start): the new modes, then the answer.
bool Firmware::StepProgramEnd() {
  if (!motion_.Empty()) return false;
  modal_ = block_.next;
  if (block_.flow == ProgramFlow::kCompleted) {
    if (!checkMode_) {
      ApplyPen(false);
      wcoCounter_ = 0;
    }
    Write("[MSG:Pgm End]\r\n");
  }
  Finish(Status::kOk);
  return false;
}

}  // namespace penrelief::fw
