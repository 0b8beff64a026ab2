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
    {0, 10, true}, {1, 25, true},   {2, 0, true},       {3, 0, true},   {4, 0, true},
    {5, 0, true},  {6, 0, true},    {12, 0.002, false}, {13, 0, true},  {21, 0, true},
    {23, 0, true}, {24, 25, false}, {26, 250, true},    {27, 1, false}, {30, 1000, true},
    {31, 0, true}, {32, 0, true},
};

}  // namespace

Status Firmware::Init(Hal* hal, const Settings& defaults, int rxBufferBytes) {
  hal_ = hal;
  if (hal == nullptr || hal->Version() != Hal::kVersion) return Status::kSettingDisabled;
  settings_ = defaults;
  counters_ = FirmwareCounters();
  penDown_ = false;
  stage_ = Stage::kNone;
  hal_->LoadSettings(&settings_);
  rxSize_ = rxBufferBytes < 1 ? 1 : (rxBufferBytes > kMaxRxBuffer ? kMaxRxBuffer : rxBufferBytes);
  motion_.Configure(settings_, hal_);
  lastTick_ = hal_->NowSeconds();
  alarm_ = settings_.homing;  // GRBL: homing enabled means alarm at power-up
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
    default:
      break;
  }
  if (c >= 0x80) return;  // GRBL's extended real-time commands: not modelled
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

// GRBL's printFloat: fixed decimals, rounded half away from zero.
void Firmware::WriteNumber(double v, int decimals) {
  char buf[32];
  int n = 0;
  double scale = 1;
  for (int i = 0; i < decimals; ++i) scale *= 10;
  double scaled = std::round(std::fabs(v) * scale);
  if (v < 0 && scaled > 0) buf[n++] = '-';
  if (scaled > 9e15) scaled = 9e15;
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

void Firmware::Banner() {
  Write(kBanner);
  if (alarm_) Write(kUnlockHint);
}

// GRBL's soft reset: motion stops (a move cut short loses position: alarm 3),
// buffers empty, the parser returns to its defaults, the pen lifts.
void Firmware::Reset() {
  if (!motion_.Empty() || stage_ == Stage::kHoming) {
    alarm_ = true;
    ++counters_.alarms;
    counters_.lastAlarm = 3;
    Write("ALARM:3\r\n");
  }
  motion_.Stop();
  stage_ = Stage::kNone;
  criticalAlarm_ = false;
  pendingAlarm_ = Alarm::kNone;
  rxHead_ = rxCount_ = 0;
  lineLength_ = 0;
  inParen_ = inSemicolon_ = overflow_ = lineHasBytes_ = false;
  holdRequested_ = resumeRequested_ = false;
  modal_ = ModalState();
  for (int i = 0; i < 3; ++i) modal_.position[i] = motion_.Position()[i];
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
  if (stage_ == Stage::kPenWait || stage_ == Stage::kDwell) return true;
  return !motion_.Empty() && !motion_.HoldComplete();
}

MachineState Firmware::State() const {
  if (alarm_ || criticalAlarm_) return MachineState::kAlarm;
  if (stage_ == Stage::kHoming) return MachineState::kHome;
  if (motion_.Holding()) return MachineState::kHold;
  if (!motion_.Empty()) return MachineState::kRun;
  return MachineState::kIdle;
}

void Firmware::Tick() {
  double now = hal_->NowSeconds();
  double dt = now - lastTick_;
  lastTick_ = now;
  if (dt > 0) motion_.Advance(dt);
}

double Firmware::NextEventIn() const {
  double next = motion_.NextEventIn();
  if (stage_ == Stage::kPenWait || stage_ == Stage::kDwell) {
    double left = deadline_ - hal_->NowSeconds();
    next = std::fmin(next, left > 0 ? left : 0);
  }
  return next;
}

void Firmware::ReportStatus() {
  switch (State()) {
    case MachineState::kIdle:
      Write("<Idle");
      break;
    case MachineState::kRun:
      Write("<Run");
      break;
    case MachineState::kHold:
      Write(motion_.HoldComplete() ? "<Hold:0" : "<Hold:1");
      break;
    case MachineState::kAlarm:
      Write("<Alarm");
      break;
    case MachineState::kHome:
      Write("<Home");
      break;
  }
  bool machine = settings_.statusMask & 1;
  Write(machine ? "|MPos:" : "|WPos:");
  for (int i = 0; i < 3; ++i) {
    // Positions as the step counters hold them (GRBL counts steps).
    double steps = std::round(motion_.Position()[i] * settings_.stepsPerMm[i]);
    double mm = steps / settings_.stepsPerMm[i] - (machine ? 0 : modal_.g92[i]);
    if (i) Write(",");
    WriteNumber(mm, 3);
  }
  if (settings_.statusMask & 2) {
    Write("|Bf:");
    WriteNumber(motion_.BlocksFree(), 0);
    Write(",");
    WriteNumber(rxSize_ - rxCount_, 0);
  }
  Write("|FS:");
  WriteNumber(motion_.SpeedMmS() * 60.0, 0);
  Write(",");
  WriteNumber(modal_.spindleOn ? modal_.spindleS : 0, 0);
  Write(">\r\n");
}

void Firmware::Poll() {
  if (resetRequested_) {
    resetRequested_ = false;
    statusRequested_ = false;
    Reset();
  }
  ServiceAlarm();
  if (statusRequested_) {
    statusRequested_ = false;
    ReportStatus();
  }
  if (holdRequested_) {
    holdRequested_ = false;
    if (!alarm_ && stage_ != Stage::kHoming) motion_.Hold();
  }
  if (resumeRequested_) {
    resumeRequested_ = false;
    if (stage_ != Stage::kSoftLimit) motion_.Resume();
  }
  if (criticalAlarm_) return;
  Continue();
  while (stage_ == Stage::kNone && rxCount_ > 0 && !criticalAlarm_) {
    uint8_t c = rx_[rxHead_];
    rxHead_ = (rxHead_ + 1) % rxSize_;
    --rxCount_;
    ProcessChar(c);
  }
}

void Firmware::ServiceAlarm() {
  if (pendingAlarm_ == Alarm::kNone) return;
  Alarm a = pendingAlarm_;
  pendingAlarm_ = Alarm::kNone;
  motion_.Stop();
  stage_ = Stage::kNone;
  alarm_ = true;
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
    if (c == '?' || c == '!' || c == '~' || c == 0x18) {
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
  if (line_[0] == '$') {
    Status s = ExecuteSystemLine();
    if (stage_ == Stage::kNone) {
      Finish(s);
    } else {
      Continue();
    }
    return;
  }
  if (alarm_) {
    Finish(Status::kSystemGcLock);
    return;
  }
  Status s = ParseGcodeLine(line_, lineLength_, modal_, &block_);
  if (s != Status::kOk) {
    Finish(s);
    return;
  }
  stage_ = block_.penChange ? Stage::kSyncPen : block_.dwell ? Stage::kSyncDwell : Stage::kMove;
  Continue();
}

bool Firmware::InsideTravel(const double target[3]) const {
  for (int i = 0; i < 3; ++i) {
    double t = target[i] * settings_.axisSign[i];
    if (t < -1e-6 || t > settings_.maxTravelMm[i] + 1e-6) return false;
  }
  return true;
}

// The stages of one line, in GRBL's execution order: pen (spindle sync),
// dwell (buffer sync), modes and G92, motion, program end (buffer sync).
void Firmware::Continue() {
  for (;;) {
    switch (stage_) {
      case Stage::kNone:
        return;
      case Stage::kSyncPen: {
        if (!motion_.Empty()) return;
        bool down = block_.next.spindleOn && block_.next.spindleS > settings_.servoThresholdS;
        modal_.spindleOn = block_.next.spindleOn;
        modal_.spindleS = block_.next.spindleS;
        bool moves = !settings_.zPen && down != penDown_;
        ApplyPen(down);
        if (moves && settings_.penMoveSeconds > 0) {
          deadline_ = hal_->NowSeconds() + settings_.penMoveSeconds;
          stage_ = Stage::kPenWait;
        } else {
          stage_ = block_.dwell ? Stage::kSyncDwell : Stage::kMove;
        }
        break;
      }
      case Stage::kPenWait:
        if (hal_->NowSeconds() < deadline_) return;
        stage_ = block_.dwell ? Stage::kSyncDwell : Stage::kMove;
        break;
      case Stage::kSyncDwell:
        if (!motion_.Empty()) return;
        deadline_ = hal_->NowSeconds() + block_.dwellSeconds;
        stage_ = Stage::kDwell;
        break;
      case Stage::kDwell:
        if (hal_->NowSeconds() < deadline_) return;
        stage_ = Stage::kMove;
        break;
      case Stage::kMove:
        if (block_.move) {
          if (settings_.softLimits && !InsideTravel(block_.next.position)) {
            // GRBL's limits_soft_check: hold, then alarm 2 once stopped.
            motion_.Hold();
            stage_ = Stage::kSoftLimit;
            break;
          }
          if (motion_.Full()) return;
          motion_.Push(block_.next.position, block_.next.feedMmMin, block_.next.rapid);
        }
        if (block_.programEnd) {
          stage_ = Stage::kSyncEnd;
          break;
        }
        modal_ = block_.next;
        Finish(Status::kOk);
        return;
      case Stage::kSyncEnd:
        if (!motion_.Empty()) return;
        modal_ = block_.next;
        ApplyPen(false);
        Write("[MSG:Pgm End]\r\n");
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
  for (const FixedSetting& f : kFixedSettings) rows[n++] = {f.id, f.value, f.integer};
  rows[n++] = {10, static_cast<double>(settings_.statusMask), true};
  rows[n++] = {11, settings_.junctionDeviationMm, false};
  rows[n++] = {20, settings_.softLimits ? 1.0 : 0.0, true};
  rows[n++] = {22, settings_.homing ? 1.0 : 0.0, true};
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
  Write(modal_.rapid ? "[GC:G0 G54 G17 " : "[GC:G1 G54 G17 ");
  Write(modal_.inches ? "G20 " : "G21 ");
  Write(modal_.incremental ? "G91 G94 " : "G90 G94 ");
  Write(modal_.spindleOn ? "M3 M9 T0 F" : "M5 M9 T0 F");
  WriteNumber(modal_.feedMmMin / (modal_.inches ? 25.4 : 1.0), 0);
  Write(" S");
  WriteNumber(modal_.spindleS, 0);
  Write("]\r\n");
}

Status Firmware::SetSetting(int id, double value) {
  if (value < 0) return Status::kNegativeValue;
  Settings s = settings_;
  if (id >= 100 && id <= 132 && id % 10 <= 2) {
    int axis = id % 10;
    if (value <= 0 && id < 130) return Status::kInvalidStatement;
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
  } else if (id == 10) {
    if (value > kMaxIntegerSetting) return Status::kInvalidStatement;
    s.statusMask = static_cast<int>(value);
  } else if (id == 11) {
    s.junctionDeviationMm = value;
  } else if (id == 20) {
    if (value != 0 && !s.homing) return Status::kSoftLimitError;  // GRBL needs homing first
    s.softLimits = value != 0;
  } else if (id == 22) {
    s.homing = value != 0;
    if (!s.homing) s.softLimits = false;  // GRBL: soft limits need homing
  } else if (id == 25) {
    if (value <= 0) return Status::kInvalidStatement;
    s.homingSeekMmMin = value;
  } else {
    const FixedSetting* known = nullptr;
    for (const FixedSetting& f : kFixedSettings)
      if (f.id == id) known = &f;
    if (known == nullptr) return Status::kInvalidStatement;
    if (known->integer && value > kMaxIntegerSetting) return Status::kInvalidStatement;
    if (id == 0 && value < 3) return Status::kSettingStepPulseMin;
  }
  settings_ = s;
  motion_.UpdateSettings(settings_);
  hal_->StoreSettings(settings_);
  return Status::kOk;
}

// GRBL's system_execute_line: $, $$, $G, $I, $X, $H, $N=value.
Status Firmware::ExecuteSystemLine() {
  const char* l = line_;
  int n = lineLength_;
  bool busy = !motion_.Empty() || motion_.Holding();
  if (n == 1) {
    Write("[HLP:$$ $# $G $I $N $x=val $Nx=line $J=line $SLP $C $X $H ~ ! ? ctrl-x]\r\n");
    return Status::kOk;
  }
  if (n == 2) {
    switch (l[1]) {
      case 'G':
        ReportParserState();
        return Status::kOk;
      case 'I':
        Write("[VER:1.1h.20190830:]\r\n[OPT:V,15,128]\r\n");
        return Status::kOk;
      case '$':
        if (busy) return Status::kIdleError;
        ReportSettings();
        return Status::kOk;
      case 'X':
        if (busy) return Status::kIdleError;
        if (alarm_) {
          alarm_ = false;
          Write("[MSG:Caution: Unlocked]\r\n");
        }
        return Status::kOk;
      case 'H': {
        if (!settings_.homing) return Status::kSettingDisabled;
        if (busy) return Status::kIdleError;
        // The switches sit at the machine origin: a seek there, then idle.
        ApplyPen(false);
        double home[3] = {0, 0, 0};
        alarm_ = false;
        motion_.Push(home, settings_.homingSeekMmMin, false);
        stage_ = Stage::kHoming;  // Continue answers once the seek ends
        return Status::kOk;
      }
      default:
        return Status::kInvalidStatement;
    }
  }
  int pos = 1;
  double id = 0, value = 0;
  if (!ReadNumber(l, n, &pos, &id) || pos >= n || l[pos] != '=') return Status::kInvalidStatement;
  ++pos;
  if (!ReadNumber(l, n, &pos, &value) || pos != n) return Status::kBadNumberFormat;
  if (busy) return Status::kIdleError;
  // GRBL: a setting number past 255 is not a statement it knows.
  if (id > kMaxIntegerSetting || id != std::trunc(id)) return Status::kInvalidStatement;
  return SetSetting(static_cast<int>(id), value);
}

}  // namespace penrelief::fw
