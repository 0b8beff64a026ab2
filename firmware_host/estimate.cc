#include "firmware_host/estimate.h"

#include <cmath>

#include "firmware_host/firmware.h"
#include "firmware_host/pen_tracker.h"

namespace penrelief::fw {
namespace {

// A HAL on a virtual clock that measures the pen's travel and drops output.
class EstimateHal final : public Hal {
 public:
  EstimateHal(bool zPen, double zPenDownMm) : pen(zPen, zPenDownMm) {}
  double now = 0;
  PenTracker pen;

  double NowSeconds() override { return now; }
  void AxesMoved(const double mm[3]) override { pen.MoveTo(mm); }
  void SetPen(bool down, double) override { pen.SetServo(down); }
  void SerialWrite(const char*, size_t) override {}
  bool LoadSettings(Settings*) override { return false; }
  void StoreSettings(const Settings&) override {}
};

// Runs the machine to its next event, an M0 pause to its end when
// `pauseSeconds` is not negative; false when nothing can happen (an alarm,
// or a line that waits for ever).
bool Step(Firmware& fw, EstimateHal& hal, double pauseSeconds, EstimateResult& result) {
  double dt = fw.NextEventIn();
  if (dt >= Firmware::kNever && fw.ProgramPaused() && pauseSeconds >= 0) {
    if (hal.now + pauseSeconds > kEstimateHorizonS) return false;
    hal.now += pauseSeconds;
    result.pauseSeconds += pauseSeconds;
    ++result.pauses;
    fw.OnRxByte('~');
    fw.Poll();
    return true;
  }
  if (dt >= Firmware::kNever) return false;
  if (hal.now + dt > kEstimateHorizonS) return false;
  ++result.clockSteps;
  hal.now += dt;
  fw.Tick();
  fw.Poll();
  return true;
}

}  // namespace

EstimateResult EstimateProgram(const Settings& s, const char* gcode, size_t length,
                               double* lineDone, size_t lineCapacity, double pauseSeconds) {
  EstimateResult result;
  Settings settings = s;
  settings.softLimits = false;
  settings.homing = false;

  EstimateHal hal(s.zPen, s.zPenDownMm);
  Firmware fw;
  fw.Init(&hal, settings);
  fw.SetFaults(LineFaults());
  int64_t errorsBefore = fw.Counters().errorReplies;
  int64_t alarmsBefore = fw.Counters().alarms;
  size_t pos = 0;
  int lineIndex = 0;
  bool stuck = false;
  while (pos < length && !stuck) {
    size_t end = pos;
    while (end < length && gcode[end] != '\n') ++end;
    ++lineIndex;
    while (!fw.Ready()) {
      if (!Step(fw, hal, pauseSeconds, result)) {
        stuck = true;
        break;
      }
    }
    if (stuck) break;
    fw.FeedLine(gcode + pos, end - pos);
    fw.FeedLine("\n", 1);
    if (lineDone != nullptr && static_cast<size_t>(lineIndex) <= lineCapacity) {
      // The line is answered once it is planned (or, for a dwell or pen move, done).
      while (!fw.Ready() && Step(fw, hal, pauseSeconds, result)) {
      }
      lineDone[lineIndex - 1] = hal.now;
    }
    if (fw.Counters().errorReplies != errorsBefore && result.errorLine == 0) {
      result.errorLine = lineIndex;
      result.errorCode = fw.Counters().lastError;
    }
    errorsBefore = fw.Counters().errorReplies;
    pos = end + 1;
    if (fw.Counters().alarms != alarmsBefore) stuck = true;
  }
  while (!stuck && (!fw.Ready() || fw.Working())) {
    if (!Step(fw, hal, pauseSeconds, result)) break;
  }
  if (fw.Counters().alarms != alarmsBefore && result.errorCode == 0) {
    result.errorLine = lineIndex;
    result.errorCode = -fw.Counters().lastAlarm;
  }
  if (fw.NextEventIn() < Firmware::kNever && hal.now + fw.NextEventIn() > kEstimateHorizonS) {
    result.pastHorizon = true;
    result.horizonLine = lineIndex;
  }
  result.stalled = stuck && result.errorCode == 0 && !result.pastHorizon;
  result.seconds = hal.now;
  result.dwellSeconds = fw.DwellSeconds();
  result.stopDelaySeconds = fw.StopDelaySeconds();
  result.penDownMm = hal.pen.DownMm();
  result.penUpMm = hal.pen.UpMm();
  result.penLifts = hal.pen.Lifts();
  result.lines = fw.Counters().linesReceived;
  return result;
}

}  // namespace penrelief::fw
