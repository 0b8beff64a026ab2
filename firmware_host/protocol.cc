// The firmware's serial protocol (GRBL 1.1's protocol.c, serial.c and the
// main loop of main.c): the receive interrupt, real-time commands, line
// assembly, answers, alarms and the soft reset.
#include <cmath>

#include "firmware_host/firmware.h"

namespace penrelief::fw {

Status Firmware::Init(Hal* hal, const Settings& defaults, int rxBufferBytes) {
  hal_ = hal;
  if (hal == nullptr || hal->Version() != Hal::kVersion) return Status::kSettingDisabled;
  settings_ = defaults_ = defaults;
  RestoreFixedSettings();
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
}  // namespace penrelief::fw
