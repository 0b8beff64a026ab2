// The firmware's reports (GRBL 1.1's report.c and print.c): numbers as
// printFloat prints them, the banner, the status report with its refresh
// counters, $$, $G, $# and the probe report.
#include <cmath>
#include <cstring>

#include "firmware_host/firmware.h"
#include "firmware_host/fixed_settings.h"

namespace penrelief::fw {
namespace {

constexpr const char* kBanner = "\r\nGrbl 1.1h ['$' for help]\r\n";
constexpr const char* kUnlockHint = "[MSG:'$H'|'$X' to unlock]\r\n";
constexpr double kRpmMax = 1000, kRpmMin = 0;  // $30, $31

}  // namespace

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

void Firmware::ReportSettings() {
  struct Row {
    int id;
    double value;
    bool integer;
  };
  Row rows[64];
  int n = 0;
  for (int i = 0; i < kFixedSettingCount; ++i)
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
}  // namespace penrelief::fw
