// The firmware core: GRBL 1.1's serial protocol (protocol.c, serial.c,
// system.c, report.c) over the parser and the planner, in embedded style: no
// heap, fixed buffers, no exceptions, status codes. One object is one board.
// As grblHAL splits it: protocol.cc (receive, real-time commands, lines,
// reset), report.cc (what is printed), system.cc ($ commands and settings)
// and executor.cc (a checked line's stages and the motion it plans).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware_host/gcode.h"
#include "firmware_host/hal.h"
#include "firmware_host/motion.h"
#include "firmware_host/settings.h"
#include "firmware_host/status.h"

namespace penrelief::fw {

enum class MachineState : uint8_t { kIdle, kRun, kHold, kJog, kAlarm, kHome, kCheck, kSleep };

// Test-only faults the simulator injects into the line path.
struct LineFaults {
  int64_t errorOnLine = -1;  // answer error:errorCode to this line (1-based), skip it
  uint8_t errorCode = 20;
  int64_t alarmOnLine = -1;  // raise ALARM:alarmCode when this line arrives
  uint8_t alarmCode = 1;
};

struct FirmwareCounters {
  int64_t linesReceived = 0;  // non-empty lines ended by '\n' or '\r'
  int64_t okReplies = 0, errorReplies = 0;
  int64_t bytesLost = 0;  // arrived while the receive buffer was full
  int64_t alarms = 0;
  int lastError = 0;  // N of the latest error:N
  int lastAlarm = 0;  // N of the latest ALARM:N
};

class Firmware {
 public:
  static constexpr int kLineBufferSize = 80;  // GRBL's LINE_BUFFER_SIZE: 79 characters
  static constexpr int kMaxRxBuffer = 1024;
  static constexpr double kNever = 1e30;

  // Main loop, once: reads settings through the HAL, prints the banner.
  // Fails (kSettingDisabled) on a HAL of another version.
  Status Init(Hal* hal, const Settings& defaults, int rxBufferBytes = 128);

  // Receive interrupt: one byte from the host. ? ! ~ and 0x18 act at once and
  // take no buffer space; other bytes past the buffer's size are lost.
  void OnRxByte(uint8_t c);
  // Main loop: acts on real-time requests, runs the line in progress, then
  // reads and executes buffered lines until one has to wait. Never blocks.
  void Poll();
  // Step timer: integrates motion and timers up to Hal::NowSeconds().
  void Tick();
  // Seconds from now to the next thing Tick would finish (a block end, a
  // dwell, a stop delay); kNever when nothing runs. Never less than
  // ClockResolution(Hal::NowSeconds()) unless 0 (due now).
  double NextEventIn() const;
  // The smallest step a clock reading `now` seconds surely advances by (4 ulps).
  static double ClockResolution(double now);

  // Main loop (host tools): true when no line is waiting to finish, so a
  // fed line would be acted on at once.
  bool Ready() const { return stage_ == Stage::kNone && !criticalAlarm_; }
  // Main loop (host tools): runs the bytes of one line through the receive
  // path's line assembly without the receive buffer (an infinitely fast link).
  void FeedLine(const char* line, size_t n);
  // Any context: raises an alarm as a limit switch or fault would.
  void RaiseAlarm(Alarm alarm);

  // True while motion, a dwell or a stop delay is under way.
  bool Working() const;
  MachineState State() const;
  bool PenDown() const { return penDown_; }
  const double* Position() const { return motion_.Position(); }
  double SpeedMmS() const { return motion_.SpeedMmS(); }
  const FirmwareCounters& Counters() const { return counters_; }
  const Settings& CurrentSettings() const { return settings_; }
  void SetFaults(const LineFaults& faults) { faults_ = faults; }
  int RxBytesUsed() const { return rxCount_; }
  // Seconds of GRBL's $1 stop delay so far (the estimate's breakdown).
  double StopDelaySeconds() const { return motion_.StopDelaySeconds(); }
  // Seconds of G4 dwell so far.
  double DwellSeconds() const { return dwellTotal_; }
  int PlannerBlocksFree() const { return motion_.BlocksFree(); }
  // A G4 dwell is being waited out (the firmware waits nowhere else but the $1 stop delay).
  bool Dwelling() const { return stage_ == Stage::kDwell; }

 private:
  enum class Stage : uint8_t {
    kNone,
    kSyncPen,
    kSyncDwell,
    kDwell,
    kHomeMoves,  // G28/G30: the intermediate point, then the stored one
    kMove,       // a line, a probe, or the next arc segments
    kProbeEnd,
    kSyncFlow,
    kPaused,  // M0: until cycle start
    kSyncEnd,
    kHoming,
    kSoftLimit
  };
  // mc_arc's segment generator, run as the planner makes room.
  struct ArcState {
    double center[2], r[2], offset[2];
    double thetaPerSegment, linearPerSegment, cosT, sinT;
    double position[3], target[3];
    int axis0, axis1, axisLinear;
    int segments, next, count;
    double feedMmMin;
  };
  // protocol.cc
  void ProcessChar(uint8_t c);
  void EndLine();
  void ServiceAlarm();
  void Finish(Status status);
  void Reset();
  void ApplyOverride(uint8_t c);
  // report.cc
  void Banner();
  void ReportStatus();
  void ReportSettings();
  void ReportParserState();
  void ReportNgc();
  void ReportProbe();
  double SpindleSpeed() const;
  void WriteAxes(const double v[3]);
  void Write(const char* s);
  void WriteNumber(double v, int decimals);
  // system.cc
  Status ExecuteSystemLine();
  Status SystemAnyState(char command, bool busy);
  Status SystemHome();
  Status SystemBuildInfo();
  Status SystemRestore();
  Status SystemSetting();
  Status SetSetting(int id, double value);
  void RestoreFixedSettings();
  // executor.cc
  void ExecuteLine();
  void Continue();  // advances the pending line's stages
  bool ContinueStage();
  bool StepSyncPen();
  bool StepCoordinatesAndHome();
  bool StepMove();
  bool StepProbeEnd();
  bool StepProgramEnd();
  void ApplyPen(bool down);
  bool InsideTravel(const double target[3]) const;
  bool PlanLine(const double target[3], double feedMmMin, bool rapid);
  void StartArc();
  bool PushArcSegments();
  void SoftLimitHit();

  Hal* hal_ = nullptr;
  Settings settings_;
  Motion motion_;
  ModalState modal_;
  CoordData coords_;  // GRBL's EEPROM coordinate data: kept across resets
  GcodeBlock block_;
  ArcState arc_;
  int homeStep_ = 0;
  double probe_[3] = {0, 0, 0};
  bool checkMode_ = false, sleeping_ = false, jogging_ = false, jogCancel_ = false;
  bool okOwed_ = false;  // a soft-limit alarm's line answers ok after the reset
  bool announceSleep_ = false;
  Settings defaults_;
  double fixedValues_[16] = {};           // $N=value for the settings a plotter does not use
  char buildInfo_[kLineBufferSize] = {};  // $I=text
  int feedOv_ = 100, rapidOv_ = 100, spindleOv_ = 100;
  int wcoCounter_ = 0, ovCounter_ = 0;
  double dwellTotal_ = 0;
  Stage stage_ = Stage::kNone;
  double deadline_ = 0;
  double lastTick_ = 0;
  bool penDown_ = false;
  bool alarm_ = false, criticalAlarm_ = false;
  bool resetRequested_ = false, statusRequested_ = false;
  bool holdRequested_ = false, resumeRequested_ = false, jogCancelRequested_ = false;
  uint8_t overrideRequests_[8] = {};
  int overrideCount_ = 0;
  Alarm pendingAlarm_ = Alarm::kNone;

  uint8_t rx_[kMaxRxBuffer];
  int rxSize_ = 128, rxHead_ = 0, rxCount_ = 0;
  char line_[kLineBufferSize];
  int lineLength_ = 0;
  bool inParen_ = false, inSemicolon_ = false, overflow_ = false, lineHasBytes_ = false;

  LineFaults faults_;
  FirmwareCounters counters_;
};

}  // namespace penrelief::fw
