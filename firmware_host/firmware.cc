#include "firmware_host/firmware.h"

#include <cmath>
#include <cstring>

namespace penrelief::fw {
namespace {

constexpr const char* kBanner = "\r\nGrbl 1.1h ['$' for help]\r\n";
constexpr const char* kUnlockHint = "[MSG:'$H'|'$X' to unlock]\r\n";
// GRBL keeps setting numbers and integer settings in 8 bits; larger values are
// refused (error:3) before any conversion.
constexpr double kMaxIntegerSetting = 255;

// GRBL settings a pen plotter does not model: printed by $$ with GRBL's
// defaults, accepted by $N=value and otherwise ignored.
struct FixedSetting {
  int id;
  double value;
  bool integer;
};
constexpr FixedSetting kFixedSettings[] = {
    {0, 10, true},  {2, 0, true},      {3, 0, true},   {4, 0, true},    {5, 0, true},
    {6, 0, true},   {13, 0, true},     {21, 0, true},  {24, 25, false}, {26, 250, true},
    {27, 1, false}, {30, 1000, false}, {31, 0, false}, {32, 0, true},
};
constexpr double kRpmMax = 1000, kRpmMin = 0;  // $30, $31
constexpr double kArcAngularEpsilon = 5e-7;    // GRBL's ARC_ANGULAR_TRAVEL_EPSILON
constexpr int kArcCorrection = 12;             // GRBL's N_ARC_CORRECTION
constexpr double kPi = 3.14159265358979323846;

}  // namespace

Status Firmware::Init(Hal* hal, const Settings& defaults, int rxBufferBytes) {
  hal_ = hal;
  if (hal == nullptr || hal->Version() != Hal::kVersion) return Status::kSettingDisabled;
  settings_ = defaults_ = defaults;
  for (size_t i = 0; i < sizeof kFixedSettings / sizeof kFixedSettings[0]; ++i)
    fixedValues_[i] = kFixedSettings[i].value;
  counters_ = FirmwareCounters();
  penDown_ = false;
  stage_ = Stage::kNone;
  hal_->LoadSettings(&settings_);
  if (!settings_.homing) settings_.softLimits = false;  // GRBL refuses $20=1 without $22=1
  rxSize_ = rxBufferBytes < 1 ? 1 : (rxBufferBytes > kMaxRxBuffer ? kMaxRxBuffer : rxBufferBytes);
  motion_.Configure(settings_, hal_);
  lastTick_ = hal_->NowSeconds();
  alarm_ = settings_.homing;  // GRBL: homing enabled means alarm at power-up
  okOwed_ = false;
  Reset();
  return Status::kOk;
}

void Firmware::OnRxByte(uint8_t c) {
  switch (c) {
    case '?':
      statusRequested_ = true;
      return;
    case '!':
      holdRequested_ = true;
      return;
    case '~':
      resumeRequested_ = true;
      return;
    case 0x18:
      resetRequested_ = true;
      return;
    case 0x85:
      jogCancelRequested_ = true;
      return;
    default:
      break;
  }
  if (c >= 0x80) {
    // GRBL's overrides (0x90-0x9D) and coolant toggles (0xA0, 0xA1); other
    // extended bytes are dropped.
    if (((c >= 0x90 && c <= 0x9D) || c == 0xA0 || c == 0xA1) && overrideCount_ < 8)
      overrideRequests_[overrideCount_++] = c;
    return;
  }
  if (rxCount_ >= rxSize_) {
    ++counters_.bytesLost;
    return;
  }
  rx_[(rxHead_ + rxCount_) % rxSize_] = c;
  ++rxCount_;
}

void Firmware::RaiseAlarm(Alarm alarm) {
  pendingAlarm_ = alarm;
}

void Firmware::Write(const char* s) {
  hal_->SerialWrite(s, std::strlen(s));
}

// GRBL's printFloat: fixed decimals, rounded half away from zero. A value
// that is not a number prints as 0 and one past 9e15 as 9e15 (GRBL's own
// integer cast of those is undefined).
void Firmware::WriteNumber(double v, int decimals) {
  char buf[32];
  int n = 0;
  double scale = 1;
  for (int i = 0; i < decimals; ++i) scale *= 10;
  double scaled = std::isnan(v) ? 0.0 : std::round(std::fabs(v) * scale);
  if (v < 0 && scaled > 0) buf[n++] = '-';
  if (!(scaled <= 9e15)) scaled = 9e15;
  uint64_t whole = static_cast<uint64_t>(scaled);
  char digits[24];
  int d = 0;
  do {
    digits[d++] = static_cast<char>('0' + whole % 10);
    whole /= 10;
  } while (whole > 0 || d <= decimals);
  for (int i = d - 1; i >= 0; --i) {
    buf[n++] = digits[i];
    if (i == decimals && decimals > 0) buf[n++] = '.';
  }
  hal_->SerialWrite(buf, static_cast<size_t>(n));
}

void Firmware::WriteAxes(const double v[3]) {
  for (int i = 0; i < 3; ++i) {
    if (i) Write(",");
    WriteNumber(v[i], 3);
  }
}

void Firmware::Banner() {
  Write(kBanner);
  if (alarm_) Write(kUnlockHint);
}

// GRBL's soft reset: motion stops (a move cut short loses position: alarm 3),
// buffers empty, the parser returns to its defaults, the pen lifts; the
// coordinate data stays (GRBL keeps it in EEPROM).
void Firmware::Reset() {
  if (okOwed_) Write("ok\r\n");  // the soft-limited line returns once the reset ends its wait
  okOwed_ = false;
  if (!motion_.Empty() || stage_ == Stage::kHoming) {
    alarm_ = true;
    ++counters_.alarms;
    counters_.lastAlarm = 3;
    Write("ALARM:3\r\n");
  }
  if (sleeping_) alarm_ = true;  // GRBL wakes from sleep into the alarm lock
  motion_.Stop();
  stage_ = Stage::kNone;
  criticalAlarm_ = false;
  for (int i = 0; i < 3; ++i) probe_[i] = 0;
  pendingAlarm_ = Alarm::kNone;
  rxHead_ = rxCount_ = 0;
  lineLength_ = 0;
  inParen_ = inSemicolon_ = overflow_ = lineHasBytes_ = false;
  holdRequested_ = resumeRequested_ = jogCancelRequested_ = false;
  overrideCount_ = 0;
  checkMode_ = sleeping_ = jogging_ = jogCancel_ = false;
  feedOv_ = rapidOv_ = spindleOv_ = 100;
  motion_.SetOverrides(100, 100);
  wcoCounter_ = ovCounter_ = 0;
  modal_ = ModalState();
  for (int i = 0; i < 3; ++i) {
    modal_.position[i] = motion_.Position()[i];
    modal_.coordSystem[i] = coords_.wcs[0][i];
  }
  ApplyPen(false);
  Banner();
}

void Firmware::ApplyPen(bool down) {
  if (settings_.zPen) return;
  if (down != penDown_) {
    penDown_ = down;
    hal_->SetPen(down, modal_.spindleS);
  }
}

bool Firmware::Working() const {
  if (stage_ == Stage::kDwell) return true;
  return !motion_.Empty() && !motion_.HoldComplete();
}

MachineState Firmware::State() const {
  if (alarm_ || criticalAlarm_) return MachineState::kAlarm;
  if (sleeping_) return MachineState::kSleep;
  if (stage_ == Stage::kHoming) return MachineState::kHome;
  if (checkMode_) return MachineState::kCheck;
  if (jogging_) return MachineState::kJog;
  if (motion_.Holding() || stage_ == Stage::kPaused) return MachineState::kHold;
  if (!motion_.Empty() || stage_ == Stage::kDwell) return MachineState::kRun;
  return MachineState::kIdle;
}

void Firmware::Tick() {
  double now = hal_->NowSeconds();
  double dt = now - lastTick_;
  lastTick_ = now;
  if (dt > 0) motion_.Advance(dt);
}

double Firmware::NextEventIn() const {
  const double now = hal_->NowSeconds();
  double next = motion_.NextEventIn();
  if (stage_ == Stage::kDwell) {
    double left = deadline_ - now;
    next = std::fmin(next, left > 0 ? left : 0);
  }
  // An event closer than the clock can tell from now would never come: after
  // days of virtual time a block's last nanometre takes less than one ulp.
  return next > 0 ? std::fmax(next, ClockResolution(now)) : next;
}

double Firmware::ClockResolution(double now) {
  return 4 * (std::nextafter(std::fabs(now), kNever) - std::fabs(now));
}

// GRBL's sys.spindle_speed: S with its override, within $31..$30 (0 when off).
double Firmware::SpindleSpeed() const {
  if (!modal_.spindleOn) return 0;
  double rpm = modal_.spindleS * spindleOv_ / 100.0;
  if (kRpmMin >= kRpmMax || rpm >= kRpmMax) return kRpmMax;
  if (rpm <= kRpmMin) return rpm == 0 ? 0 : kRpmMin;
  return rpm;
}

void Firmware::ReportStatus() {
  MachineState state = State();
  switch (state) {
    case MachineState::kIdle:
      Write("<Idle");
      break;
    case MachineState::kRun:
      Write("<Run");
      break;
    case MachineState::kHold:
      Write(stage_ == Stage::kPaused || motion_.HoldComplete() ? "<Hold:0" : "<Hold:1");
      break;
    case MachineState::kJog:
      Write("<Jog");
      break;
    case MachineState::kAlarm:
      Write("<Alarm");
      break;
    case MachineState::kHome:
      Write("<Home");
      break;
    case MachineState::kCheck:
      Write("<Check");
      break;
    case MachineState::kSleep:
      Write("<Sleep");
      break;
  }
  bool machine = settings_.statusMask & 1;
  double wco[3], pos[3];
  for (int i = 0; i < 3; ++i) {
    wco[i] = modal_.WorkOffset(i);
    // Positions as the step counters hold them (GRBL counts steps); an axis
    // of 0 steps/mm never moves (Motion::Push), GRBL would divide by zero.
    const double spm = settings_.stepsPerMm[i];
    const double at = motion_.Position()[i];
    pos[i] = (spm > 0 ? std::round(at * spm) / spm : at) - (machine ? 0 : wco[i]);
  }
  Write(machine ? "|MPos:" : "|WPos:");
  WriteAxes(pos);
  if (settings_.statusMask & 2) {
    Write("|Bf:");
    WriteNumber(motion_.BlocksFree(), 0);
    Write(",");
    WriteNumber(rxSize_ - rxCount_, 0);
  }
  Write("|FS:");
  WriteNumber(motion_.SpeedMmS() * 60.0, 0);
  Write(",");
  WriteNumber(SpindleSpeed(), 0);
  // GRBL's refresh counters: WCO every 10 reports idle (30 busy), Ov every 10 (20 busy).
  bool busy = state == MachineState::kRun || state == MachineState::kHold ||
              state == MachineState::kJog || state == MachineState::kHome;
  if (wcoCounter_ > 0) {
    --wcoCounter_;
  } else {
    wcoCounter_ = busy ? 29 : 9;
    if (ovCounter_ == 0) ovCounter_ = 1;
    Write("|WCO:");
    WriteAxes(wco);
  }
  if (ovCounter_ > 0) {
    --ovCounter_;
  } else {
    ovCounter_ = busy ? 19 : 9;
    Write("|Ov:");
    WriteNumber(feedOv_, 0);
    Write(",");
    WriteNumber(rapidOv_, 0);
    Write(",");
    WriteNumber(spindleOv_, 0);
    if (modal_.spindleOn || modal_.flood) {
      Write("|A:");
      if (modal_.spindleOn) Write(modal_.spindleCcw ? "C" : "S");
      if (modal_.flood) Write("F");
    }
  }
  Write(">\r\n");
}

// GRBL's protocol_exec_rt_system override handling: feed 0x90 reset, 0x91/0x92
// +-10, 0x93/0x94 +-1 within 10..200; rapid 0x95 100, 0x96 50, 0x97 25;
// spindle 0x99 reset, 0x9A/0x9B +-10, 0x9C/0x9D +-1 within 10..200; 0xA1
// toggles flood (0xA0, mist, is not built in GRBL's default).
void Firmware::ApplyOverride(uint8_t c) {
  int feed = feedOv_, rapid = rapidOv_, spindle = spindleOv_;
  switch (c) {
    case 0x90:
      feed = 100;
      break;
    case 0x91:
      feed += 10;
      break;
    case 0x92:
      feed -= 10;
      break;
    case 0x93:
      feed += 1;
      break;
    case 0x94:
      feed -= 1;
      break;
    case 0x95:
      rapid = 100;
      break;
    case 0x96:
      rapid = 50;
      break;
    case 0x97:
      rapid = 25;
      break;
    case 0x99:
      spindle = 100;
      break;
    case 0x9A:
      spindle += 10;
      break;
    case 0x9B:
      spindle -= 10;
      break;
    case 0x9C:
      spindle += 1;
      break;
    case 0x9D:
      spindle -= 1;
      break;
    case 0xA1:
      if (!alarm_ && !criticalAlarm_ && !checkMode_) {
        modal_.flood = !modal_.flood;
        ovCounter_ = 0;
      }
      return;
    default:
      return;
  }
  feed = feed < 10 ? 10 : (feed > 200 ? 200 : feed);
  spindle = spindle < 10 ? 10 : (spindle > 200 ? 200 : spindle);
  if (feed != feedOv_ || rapid != rapidOv_ || spindle != spindleOv_) {
    bool motionChange = feed != feedOv_ || rapid != rapidOv_;
    feedOv_ = feed;
    rapidOv_ = rapid;
    spindleOv_ = spindle;
    ovCounter_ = 0;  // report the change at once
    if (motionChange) motion_.SetOverrides(feedOv_, rapidOv_);
  }
}

void Firmware::Poll() {
  if (resetRequested_) {
    resetRequested_ = false;
    statusRequested_ = false;
    Reset();
  }
  ServiceAlarm();
  for (int i = 0; i < overrideCount_; ++i) ApplyOverride(overrideRequests_[i]);
  overrideCount_ = 0;
  if (statusRequested_) {
    statusRequested_ = false;
    ReportStatus();
  }
  if (sleeping_) {
    holdRequested_ = resumeRequested_ = jogCancelRequested_ = false;
    return;  // GRBL sleeps until reset
  }
  if (jogCancelRequested_) {
    jogCancelRequested_ = false;
    if (jogging_ && !jogCancel_) {
      jogCancel_ = true;
      motion_.Hold();
    }
  }
  if (holdRequested_) {
    holdRequested_ = false;
    if (jogging_) {  // GRBL: a feed hold during a jog cancels it
      jogCancel_ = true;
      motion_.Hold();
    } else if (!alarm_ && stage_ != Stage::kHoming && !checkMode_) {
      motion_.Hold();
    }
  }
  if (resumeRequested_) {
    resumeRequested_ = false;
    if (stage_ == Stage::kPaused) {
      stage_ = Stage::kNone;
      modal_ = block_.next;
      Finish(Status::kOk);
    } else if (stage_ != Stage::kSoftLimit && !jogCancel_) {
      motion_.Resume();
    }
  }
  if (jogging_) {
    if (jogCancel_ && motion_.HoldComplete()) {
      // GRBL: the rest of the jog is flushed and the parser synced to where it stopped.
      double at[3] = {motion_.Position()[0], motion_.Position()[1], motion_.Position()[2]};
      motion_.SetPosition(at);
      for (int i = 0; i < 3; ++i) modal_.position[i] = at[i];
      jogging_ = jogCancel_ = false;
    } else if (motion_.Empty()) {
      jogging_ = jogCancel_ = false;
    }
  }
  if (criticalAlarm_) return;
  Continue();
  while (stage_ == Stage::kNone && rxCount_ > 0 && !criticalAlarm_ && !resetRequested_) {
    uint8_t c = rx_[rxHead_];
    rxHead_ = (rxHead_ + 1) % rxSize_;
    --rxCount_;
    ProcessChar(c);
  }
  if (resetRequested_) {  // a line asked for a reset ($C off, $RST)
    resetRequested_ = statusRequested_ = false;
    Reset();
  }
}

void Firmware::ServiceAlarm() {
  if (pendingAlarm_ == Alarm::kNone) return;
  Alarm a = pendingAlarm_;
  pendingAlarm_ = Alarm::kNone;
  motion_.Stop();
  stage_ = Stage::kNone;
  alarm_ = true;
  jogging_ = jogCancel_ = false;
  ++counters_.alarms;
  counters_.lastAlarm = static_cast<int>(a);
  Write("ALARM:");
  WriteNumber(static_cast<int>(a), 0);
  Write("\r\n");
  if (a == Alarm::kHardLimit || a == Alarm::kSoftLimit) {
    criticalAlarm_ = true;  // GRBL: nothing but reset and status until reset
    Write("[MSG:Reset to continue]\r\n");
  }
}

void Firmware::FeedLine(const char* line, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    uint8_t c = static_cast<uint8_t>(line[i]);
    if (c == '?' || c == '!' || c == '~' || c == 0x18 || c >= 0x80) {
      OnRxByte(c);
      Poll();
      continue;
    }
    ProcessChar(c);
  }
}

// GRBL's protocol_main_loop line assembly: whitespace and control characters
// dropped, '(' ... ')' and ';' ... end of line are comments, '/' (block
// delete) ignored, lower case raised, characters past 79 flag an overflow.
void Firmware::ProcessChar(uint8_t c) {
  if (c == '\n' || c == '\r') {
    EndLine();
    return;
  }
  lineHasBytes_ = true;
  if (inParen_ || inSemicolon_ || overflow_) {
    if (c == ')' && inParen_) inParen_ = false;
    return;
  }
  if (c <= ' ' || c == '/') return;
  if (c == '(') {
    inParen_ = true;
  } else if (c == ';') {
    inSemicolon_ = true;
  } else if (lineLength_ >= kLineBufferSize - 1) {
    overflow_ = true;
  } else {
    line_[lineLength_++] = static_cast<char>(c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c);
  }
}

void Firmware::EndLine() {
  bool counted = lineHasBytes_;
  bool overflow = overflow_;
  inParen_ = inSemicolon_ = overflow_ = lineHasBytes_ = false;
  if (counted) ++counters_.linesReceived;
  int64_t index = counters_.linesReceived;
  if (counted && index == faults_.alarmOnLine) RaiseAlarm(static_cast<Alarm>(faults_.alarmCode));
  if (counted && index == faults_.errorOnLine) {
    lineLength_ = 0;
    Finish(static_cast<Status>(faults_.errorCode));
    return;
  }
  ServiceAlarm();
  if (overflow) {
    lineLength_ = 0;
    Finish(Status::kOverflow);
    return;
  }
  if (lineLength_ == 0) {
    Finish(Status::kOk);  // GRBL answers an empty or comment line with ok
    return;
  }
  ExecuteLine();
  lineLength_ = 0;
}

void Firmware::Finish(Status status) {
  stage_ = Stage::kNone;
  if (status == Status::kOk) {
    ++counters_.okReplies;
    Write("ok\r\n");
    return;
  }
  ++counters_.errorReplies;
  counters_.lastError = static_cast<int>(status);
  Write("error:");
  WriteNumber(static_cast<int>(status), 0);
  Write("\r\n");
}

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
    if (angular >= -kArcAngularEpsilon) angular -= 2 * kPi;
  } else if (angular <= kArcAngularEpsilon) {
    angular += 2 * kPi;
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
void Firmware::Continue() {
  for (;;) {
    switch (stage_) {
      case Stage::kNone:
        return;
      case Stage::kSyncPen: {
        if (block_.penChange && !checkMode_) {
          if (!motion_.Empty()) return;
          bool down = block_.next.spindleOn && block_.next.spindleS > settings_.servoThresholdS;
          modal_.spindleOn = block_.next.spindleOn;
          modal_.spindleS = block_.next.spindleS;
          ApplyPen(down);
        }
        stage_ = Stage::kSyncDwell;
        break;
      }
      case Stage::kSyncDwell:
        if (block_.nonModal == NonModal::kDwell && !checkMode_) {
          if (!motion_.Empty()) return;
          deadline_ = hal_->NowSeconds() + block_.dwellSeconds;
          dwellTotal_ += block_.dwellSeconds;
          stage_ = Stage::kDwell;
        } else {
          homeStep_ = 0;
          stage_ = Stage::kHomeMoves;
        }
        break;
      case Stage::kDwell:
        if (hal_->NowSeconds() < deadline_) return;
        homeStep_ = 0;
        stage_ = Stage::kHomeMoves;
        break;
      case Stage::kHomeMoves: {
        NonModal nm = block_.nonModal;
        bool syncs = nm == NonModal::kSetCoordData || nm == NonModal::kSetHome0 ||
                     nm == NonModal::kSetHome1 || nm == NonModal::kSetOffset ||
                     nm == NonModal::kResetOffset || block_.next.coordSelect != modal_.coordSelect;
        if (syncs && homeStep_ == 0 && !checkMode_ && !motion_.Empty()) return;
        if (nm == NonModal::kSetCoordData) {
          for (int i = 0; i < 3; ++i) coords_.wcs[block_.coordIndex][i] = block_.coordValues[i];
          wcoCounter_ = 0;
        } else if (nm == NonModal::kSetHome0 || nm == NonModal::kSetHome1) {
          double* home = nm == NonModal::kSetHome0 ? coords_.g28 : coords_.g30;
          for (int i = 0; i < 3; ++i) home[i] = modal_.position[i];
        } else if (nm == NonModal::kSetOffset || nm == NonModal::kResetOffset) {
          wcoCounter_ = 0;
        } else if (nm == NonModal::kGoHome0 || nm == NonModal::kGoHome1) {
          if (homeStep_ == 0 && block_.intermediate) {
            if (!PlanLine(block_.intermediateTarget, 0, true)) return;
            if (stage_ == Stage::kSoftLimit) break;
          }
          homeStep_ = 1;
          if (!PlanLine(block_.coordValues, 0, true)) return;
          if (stage_ == Stage::kSoftLimit) break;
        }
        if ((block_.next.coordSelect != modal_.coordSelect)) wcoCounter_ = 0;
        stage_ = Stage::kMove;
        if (block_.move &&
            (block_.next.motion == MotionMode::kCw || block_.next.motion == MotionMode::kCcw))
          StartArc();
        break;
      }
      case Stage::kMove:
        if (block_.jog) {
          if (motion_.Full()) return;
          motion_.Push(block_.target, block_.jogFeedMmMin, false, true);
          jogging_ = true;
          modal_ = block_.next;
          Finish(Status::kOk);
          return;
        }
        if (block_.move) {
          MotionMode mode = block_.next.motion;
          if (mode == MotionMode::kCw || mode == MotionMode::kCcw) {
            if (!PushArcSegments()) return;
          } else if (mode == MotionMode::kSeek || mode == MotionMode::kLinear) {
            if (!PlanLine(block_.target, block_.next.feedMmMin, mode == MotionMode::kSeek)) return;
          } else {
            if (!checkMode_) {  // a probe cycle: alone in the planner, to its end
              if (!motion_.Empty()) return;
              if (!PlanLine(block_.target, block_.next.feedMmMin, false)) return;
              if (stage_ != Stage::kSoftLimit) stage_ = Stage::kProbeEnd;
              break;
            }
          }
          if (stage_ == Stage::kSoftLimit) break;
        }
        stage_ = Stage::kSyncFlow;
        break;
      case Stage::kProbeEnd: {
        if (!motion_.Empty()) return;
        // No probe input on this machine: the probe never touches.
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
        break;
      }
      case Stage::kSyncFlow:
        if (block_.flow == ProgramFlow::kRunning) {
          modal_ = block_.next;
          Finish(Status::kOk);
          return;
        }
        if (!motion_.Empty()) return;
        if (block_.flow == ProgramFlow::kPaused && !checkMode_) {
          stage_ = Stage::kPaused;  // M0: a feed hold until cycle start
          return;
        }
        stage_ = Stage::kSyncEnd;
        break;
      case Stage::kPaused:
        return;
      case Stage::kSyncEnd:
        if (!motion_.Empty()) return;
        modal_ = block_.next;
        if (block_.flow == ProgramFlow::kCompleted) {
          if (!checkMode_) {
            ApplyPen(false);
            wcoCounter_ = 0;
          }
          Write("[MSG:Pgm End]\r\n");
        }
        Finish(Status::kOk);
        return;
      case Stage::kHoming:
        if (!motion_.Empty()) return;
        alarm_ = false;
        for (int i = 0; i < 3; ++i) modal_.position[i] = motion_.Position()[i];
        Finish(Status::kOk);
        return;
      case Stage::kSoftLimit:
        if (!motion_.HoldComplete()) return;
        stage_ = Stage::kNone;
        RaiseAlarm(Alarm::kSoftLimit);
        ServiceAlarm();
        return;
    }
  }
}

void Firmware::ReportSettings() {
  struct Row {
    int id;
    double value;
    bool integer;
  };
  Row rows[64];
  int n = 0;
  for (size_t i = 0; i < sizeof kFixedSettings / sizeof kFixedSettings[0]; ++i)
    rows[n++] = {kFixedSettings[i].id, fixedValues_[i], kFixedSettings[i].integer};
  int homingDir = 0;
  for (int i = 0; i < 3; ++i)
    if (settings_.axisSign[i] > 0) homingDir |= 1 << i;
  rows[n++] = {1, static_cast<double>(settings_.stepIdleDelayMs), true};
  rows[n++] = {10, static_cast<double>(settings_.statusMask), true};
  rows[n++] = {11, settings_.junctionDeviationMm, false};
  rows[n++] = {12, settings_.arcToleranceMm, false};
  rows[n++] = {20, settings_.softLimits ? 1.0 : 0.0, true};
  rows[n++] = {22, settings_.homing ? 1.0 : 0.0, true};
  rows[n++] = {23, static_cast<double>(homingDir), true};
  rows[n++] = {25, settings_.homingSeekMmMin, false};
  for (int i = 0; i < 3; ++i) {
    rows[n++] = {100 + i, settings_.stepsPerMm[i], false};
    rows[n++] = {110 + i, settings_.maxRateMmMin[i], false};
    rows[n++] = {120 + i, settings_.accelMmS2[i], false};
    rows[n++] = {130 + i, settings_.maxTravelMm[i], false};
  }
  // GRBL prints them in id order.
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && rows[j - 1].id > rows[j].id; --j) {
      Row t = rows[j];
      rows[j] = rows[j - 1];
      rows[j - 1] = t;
    }
  for (int i = 0; i < n; ++i) {
    Write("$");
    WriteNumber(rows[i].id, 0);
    Write("=");
    WriteNumber(rows[i].value, rows[i].integer ? 0 : 3);
    Write("\r\n");
  }
}

void Firmware::ReportParserState() {
  const ModalState& m = modal_;
  Write("[GC:G");
  switch (m.motion) {
    case MotionMode::kProbeToward:
      Write("38.2");
      break;
    case MotionMode::kProbeTowardNoError:
      Write("38.3");
      break;
    case MotionMode::kProbeAway:
      Write("38.4");
      break;
    case MotionMode::kProbeAwayNoError:
      Write("38.5");
      break;
    default:
      WriteNumber(static_cast<int>(m.motion), 0);
      break;
  }
  Write(" G");
  WriteNumber(m.coordSelect + 54, 0);
  Write(" G");
  WriteNumber(m.plane + 17, 0);
  Write(m.inches ? " G20" : " G21");
  Write(m.incremental ? " G91" : " G90");
  Write(m.inverseTime ? " G93" : " G94");
  if (stage_ == Stage::kPaused) Write(" M0");
  Write(!m.spindleOn ? " M5" : (m.spindleCcw ? " M4" : " M3"));
  Write(m.flood ? " M8" : " M9");
  Write(" T");
  WriteNumber(m.tool, 0);
  Write(" F");
  WriteNumber(m.feedMmMin, 0);  // GRBL reports mm/min unless $13=1
  Write(" S");
  WriteNumber(m.spindleS, 0);
  Write("]\r\n");
}

void Firmware::ReportProbe() {
  Write("[PRB:");
  WriteAxes(probe_);
  Write(":0]\r\n");  // never touched: there is no probe input
}

// GRBL's report_ngc_parameters: $#.
void Firmware::ReportNgc() {
  for (int k = 0; k < kCoordSystems + 2; ++k) {
    const double* v =
        k < kCoordSystems ? coords_.wcs[k] : (k == kCoordSystems ? coords_.g28 : coords_.g30);
    Write("[G");
    WriteNumber(k < kCoordSystems ? 54 + k : (k == kCoordSystems ? 28 : 30), 0);
    Write(":");
    WriteAxes(v);
    Write("]\r\n");
  }
  Write("[G92:");
  WriteAxes(modal_.g92);
  Write("]\r\n[TLO:");
  WriteNumber(modal_.toolLengthOffset, 3);
  Write("]\r\n");
  ReportProbe();
}

Status Firmware::SetSetting(int id, double value) {
  // GRBL's read_float only makes finite numbers; a value past a double's range is not one.
  if (!std::isfinite(value)) return Status::kBadNumberFormat;
  if (value < 0) return Status::kNegativeValue;
  Settings s = settings_;
  if (id >= 100 && id <= 132 && id % 10 <= 2) {
    int axis = id % 10;
    switch (id / 10) {
      case 10:
        s.stepsPerMm[axis] = value;
        break;
      case 11:
        s.maxRateMmMin[axis] = value;
        break;
      case 12:
        s.accelMmS2[axis] = value;
        break;
      case 13:
        s.maxTravelMm[axis] = value;
        break;
      default:
        return Status::kInvalidStatement;
    }
  } else if (id >= 100) {
    return Status::kInvalidStatement;
  } else if (value > kMaxIntegerSetting &&
             (id == 1 || id == 10 || id == 20 || id == 22 || id == 23)) {
    return Status::kInvalidStatement;
  } else if (id == 1) {
    s.stepIdleDelayMs = static_cast<int>(value);
  } else if (id == 10) {
    s.statusMask = static_cast<int>(value);
  } else if (id == 11) {
    s.junctionDeviationMm = value;
  } else if (id == 12) {
    s.arcToleranceMm = value;
  } else if (id == 20) {
    if (static_cast<int>(value) != 0 && !s.homing) return Status::kSoftLimitError;
    s.softLimits = static_cast<int>(value) != 0;
  } else if (id == 22) {
    s.homing = static_cast<int>(value) != 0;
    if (!s.homing) s.softLimits = false;  // GRBL: soft limits need homing
  } else if (id == 23) {
    int mask = static_cast<int>(value);
    for (int i = 0; i < 3; ++i) s.axisSign[i] = (mask >> i) & 1 ? 1 : -1;
  } else if (id == 25) {
    s.homingSeekMmMin = value;
  } else {
    int known = -1;
    for (size_t i = 0; i < sizeof kFixedSettings / sizeof kFixedSettings[0]; ++i)
      if (kFixedSettings[i].id == id) known = static_cast<int>(i);
    if (known < 0) return Status::kInvalidStatement;
    const bool integer = kFixedSettings[known].integer;
    if (integer && value > kMaxIntegerSetting) return Status::kInvalidStatement;
    if (id == 0 && value < 3) return Status::kSettingStepPulseMin;
    fixedValues_[known] = integer ? std::trunc(value) : value;  // stored, no effect on a plotter
  }
  settings_ = s;
  motion_.UpdateSettings(settings_);
  hal_->StoreSettings(settings_);
  return Status::kOk;
}

// GRBL's system_execute_line, in its order: $, $J (in ExecuteLine), $$ $G $C
// $X (any state, no trailing characters), then the idle-or-alarm commands $#
// $H $SLP $I $RST $N and $x=value.
Status Firmware::ExecuteSystemLine() {
  const char* l = line_;
  const int n = lineLength_;
  const bool cycle = !motion_.Empty() || jogging_ || stage_ != Stage::kNone;
  const bool hold = motion_.Holding() || stage_ == Stage::kPaused;
  if (n == 1) {
    Write("[HLP:$$ $# $G $I $N $x=val $Nx=line $J=line $SLP $C $X $H ~ ! ? ctrl-x]\r\n");
    return Status::kOk;
  }
  switch (l[1]) {
    case 'J':  // a jog reaches here only without its '='
      if (cycle || hold || alarm_ || checkMode_) return Status::kIdleError;
      return Status::kInvalidStatement;
    case '$':
    case 'G':
    case 'C':
    case 'X':
      if (n != 2) return Status::kInvalidStatement;
      if (l[1] == '$') {
        if (cycle || hold) return Status::kIdleError;
        ReportSettings();
      } else if (l[1] == 'G') {
        ReportParserState();
      } else if (l[1] == 'C') {
        if (checkMode_) {
          // GRBL: leaving check mode is a soft reset, after this line's ok.
          Write("[MSG:Disabled]\r\n");
          resetRequested_ = true;
          return Status::kOk;
        }
        if (alarm_ || cycle || hold || sleeping_) return Status::kIdleError;
        checkMode_ = true;
        Write("[MSG:Enabled]\r\n");
      } else {
        if (alarm_) {
          alarm_ = false;
          Write("[MSG:Caution: Unlocked]\r\n");
        }
      }
      return Status::kOk;
    default:
      break;
  }
  if (!((!cycle && !hold && !checkMode_ && !sleeping_) || alarm_)) return Status::kIdleError;
  switch (l[1]) {
    case '#':
      if (n != 2) return Status::kInvalidStatement;
      ReportNgc();
      return Status::kOk;
    case 'H': {
      if (!settings_.homing) return Status::kSettingDisabled;
      if (n != 2) return Status::kInvalidStatement;
      // The switches sit at the machine origin: a seek there, then idle.
      ApplyPen(false);
      double home[3] = {0, 0, 0};
      alarm_ = false;
      motion_.Push(home, settings_.homingSeekMmMin, false);
      stage_ = Stage::kHoming;  // Continue answers once the seek ends
      return Status::kOk;
    }
    case 'S':
      if (n != 4 || l[2] != 'L' || l[3] != 'P') return Status::kInvalidStatement;
      // GRBL's sleep: spindle off, steppers off, nothing but reset until reset.
      ApplyPen(false);
      modal_.spindleOn = false;
      sleeping_ = announceSleep_ = true;  // the message follows the ok, as GRBL's
      return Status::kOk;
    case 'I': {
      if (n > 2) {  // $I=text stores the build info line
        if (l[2] != '=') return Status::kInvalidStatement;
        int k = 0;
        for (int i = 3; i < n && k < kLineBufferSize - 1; ++i) buildInfo_[k++] = l[i];
        buildInfo_[k] = 0;
        return Status::kOk;
      }
      Write("[VER:1.1h.20190830:");
      Write(buildInfo_);
      // V: variable spindle; Z: an axis in [0, $130], GRBL's HOMING_FORCE_SET_ORIGIN frame.
      bool forceOrigin = false;
      for (int i = 0; i < 3; ++i) forceOrigin = forceOrigin || settings_.axisSign[i] > 0;
      Write(forceOrigin ? "]\r\n[OPT:VZ," : "]\r\n[OPT:V,");
      WriteNumber(settings_.plannerBlocks - 1, 0);
      Write(",");
      WriteNumber(rxSize_, 0);
      Write("]\r\n");
      return Status::kOk;
    }
    case 'R': {
      // $RST=$ defaults, $RST=# coordinate data, $RST=* both; then a reset.
      if (n != 6 || l[2] != 'S' || l[3] != 'T' || l[4] != '=') return Status::kInvalidStatement;
      char what = l[5];
      if (what != '$' && what != '#' && what != '*') return Status::kInvalidStatement;
      if (what != '#') {
        settings_ = defaults_;
        for (size_t i = 0; i < sizeof kFixedSettings / sizeof kFixedSettings[0]; ++i)
          fixedValues_[i] = kFixedSettings[i].value;
        motion_.UpdateSettings(settings_);
        hal_->StoreSettings(settings_);
      }
      if (what != '$') coords_ = CoordData();
      Write("[MSG:Restoring defaults]\r\n");
      resetRequested_ = true;
      return Status::kOk;
    }
    case 'N':
      if (n == 2) {  // no startup lines stored
        Write("$N0=\r\n$N1=\r\n");
        return Status::kOk;
      }
      return Status::kSettingDisabled;  // storing startup lines is not modelled
    default:
      break;
  }
  int pos = 1;
  double id = 0, value = 0;
  if (!ReadNumber(l, n, &pos, &id)) return Status::kBadNumberFormat;
  if (pos >= n || l[pos] != '=') return Status::kInvalidStatement;
  ++pos;
  if (!ReadNumber(l, n, &pos, &value)) return Status::kBadNumberFormat;
  // GRBL: trailing characters, or a setting number past 255 (or below 0, which
  // GRBL's uint8_t cast would wrap), are not a statement.
  if (pos != n || !(id >= 0 && id <= kMaxIntegerSetting)) return Status::kInvalidStatement;
  return SetSetting(static_cast<int>(std::trunc(id)), value);
}

}  // namespace penrelief::fw
