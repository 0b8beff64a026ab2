// The firmware's system commands (GRBL 1.1's system.c and settings.c): the
// $ lines and $N=value.
#include <cmath>

#include "firmware_host/firmware.h"
#include "firmware_host/fixed_settings.h"

namespace penrelief::fw {

namespace {

int FixedIndex(int id) {
  for (int i = 0; i < kFixedSettingCount; ++i)
    if (kFixedSettings[i].id == id) return i;
  return -1;
}

}  // namespace

Status CheckSetting(int id, double value) {
  // GRBL's read_float only makes finite numbers; a value past a double's range is not one.
  if (!std::isfinite(value)) return Status::kBadNumberFormat;
  if (value < 0) return Status::kNegativeValue;
  if (id >= 100) return id <= 132 && id % 10 <= 2 ? Status::kOk : Status::kInvalidStatement;
  switch (id) {
    case 1:
    case 10:
    case 20:
    case 22:
    case 23:
      return value > kMaxIntegerSetting ? Status::kInvalidStatement : Status::kOk;
    case 11:
    case 12:
    case 25:
      return Status::kOk;
    default:
      break;
  }
  const int known = FixedIndex(id);
  if (known < 0) return Status::kInvalidStatement;
  if (kFixedSettings[known].integer && value > kMaxIntegerSetting) return Status::kInvalidStatement;
  if (id == 0 && value < 3) return Status::kSettingStepPulseMin;
  return Status::kOk;
}

Status CheckSettingLine(const char* line, int length, int* id, double* value) {
  int pos = 1;
  double number = 0;
  if (!ReadNumber(line, length, &pos, &number)) return Status::kBadNumberFormat;
  if (pos >= length || line[pos] != '=') return Status::kInvalidStatement;
  ++pos;
  if (!ReadNumber(line, length, &pos, value)) return Status::kBadNumberFormat;
  // GRBL: trailing characters, or a setting number past 255 (or below 0, which
  // GRBL's uint8_t cast would wrap), are not a statement.
  if (pos != length || !(number >= 0 && number <= kMaxIntegerSetting))
    return Status::kInvalidStatement;
  *id = static_cast<int>(std::trunc(number));
  return CheckSetting(*id, *value);
}

// Stores a checked setting; $20=1 also needs homing on.
Status Firmware::SetSetting(int id, double value) {
  Settings s = settings_;
  if (id >= 100) {
    const int axis = id % 10;
    double* field[] = {s.stepsPerMm, s.maxRateMmMin, s.accelMmS2, s.maxTravelMm};
    field[id / 10 - 10][axis] = value;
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
    const int known = FixedIndex(id);
    // Stored, with no effect on a plotter.
    fixedValues_[known] = kFixedSettings[known].integer ? std::trunc(value) : value;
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
      return SystemAnyState(l[1], cycle || hold);
    default:
      break;
  }
  if (!((!cycle && !hold && !checkMode_ && !sleeping_) || alarm_)) return Status::kIdleError;
  switch (l[1]) {
    case '#':
      if (n != 2) return Status::kInvalidStatement;
      ReportNgc();
      return Status::kOk;
    case 'H':
      return SystemHome();
    case 'S':
      if (n != 4 || l[2] != 'L' || l[3] != 'P') return Status::kInvalidStatement;
      // GRBL's sleep: spindle off, steppers off, nothing but reset until reset.
      ApplyPen(false);
      modal_.spindleOn = false;
      sleeping_ = announceSleep_ = true;  // the message follows the ok, as GRBL's
      return Status::kOk;
    case 'I':
      return SystemBuildInfo();
    case 'R':
      return SystemRestore();
    case 'N':
      if (n == 2) {  // no startup lines stored
        Write("$N0=\r\n$N1=\r\n");
        return Status::kOk;
      }
      return Status::kSettingDisabled;  // storing startup lines is not modelled
    default:
      return SystemSetting();
  }
}

// $$ $G $C $X: GRBL runs them in any state; `busy` is a cycle or a hold.
Status Firmware::SystemAnyState(char command, bool busy) {
  switch (command) {
    case '$':
      if (busy) return Status::kIdleError;
      ReportSettings();
      return Status::kOk;
    case 'G':
      ReportParserState();
      return Status::kOk;
    case 'C':
      if (checkMode_) {
        // GRBL: leaving check mode is a soft reset, after this line's ok.
        Write("[MSG:Disabled]\r\n");
        resetRequested_ = true;
        return Status::kOk;
      }
      if (alarm_ || busy || sleeping_) return Status::kIdleError;
      checkMode_ = true;
      Write("[MSG:Enabled]\r\n");
      return Status::kOk;
    default:  // $X
      if (alarm_) {
        alarm_ = false;
        Write("[MSG:Caution: Unlocked]\r\n");
      }
      return Status::kOk;
  }
}

// $H: the switches sit at the machine origin, so a seek there, then idle.
Status Firmware::SystemHome() {
  if (!settings_.homing) return Status::kSettingDisabled;
  if (lineLength_ != 2) return Status::kInvalidStatement;
  ApplyPen(false);
  double home[3] = {0, 0, 0};
  alarm_ = false;
  motion_.Push(home, settings_.homingSeekMmMin, false);
  stage_ = Stage::kHoming;  // Continue answers once the seek ends
  return Status::kOk;
}

// $I prints the build info, $I=text stores its text.
Status Firmware::SystemBuildInfo() {
  const char* l = line_;
  const int n = lineLength_;
  if (n > 2) {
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

// $RST=$ defaults, $RST=# coordinate data, $RST=* both; then a reset.
Status Firmware::SystemRestore() {
  const char* l = line_;
  if (lineLength_ != 6 || l[2] != 'S' || l[3] != 'T' || l[4] != '=')
    return Status::kInvalidStatement;
  char what = l[5];
  if (what != '$' && what != '#' && what != '*') return Status::kInvalidStatement;
  if (what != '#') {
    settings_ = defaults_;
    RestoreFixedSettings();
    motion_.UpdateSettings(settings_);
    hal_->StoreSettings(settings_);
  }
  if (what != '$') coords_ = CoordData();
  Write("[MSG:Restoring defaults]\r\n");
  resetRequested_ = true;
  return Status::kOk;
}

// $x=value.
Status Firmware::SystemSetting() {
  int id = 0;
  double value = 0;
  Status s = CheckSettingLine(line_, lineLength_, &id, &value);
  return s == Status::kOk ? SetSetting(id, value) : s;
}

void Firmware::RestoreFixedSettings() {
  static_assert(kFixedSettingCount <=
                static_cast<int>(sizeof fixedValues_ / sizeof fixedValues_[0]));
  for (int i = 0; i < kFixedSettingCount; ++i) fixedValues_[i] = kFixedSettings[i].value;
}

}  // namespace penrelief::fw
