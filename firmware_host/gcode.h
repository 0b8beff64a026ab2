// The G-code line parser, after GRBL 1.1's gcode.c (gc_execute_line): a line
// is parsed and checked completely against the modal state, with GRBL's checks
// in GRBL's order so a line with several faults gets GRBL's first error, before
// anything changes; the result says what to execute in GRBL's order (pen,
// coolant, dwell, coordinate data, motion, program flow). Lines arrive without
// spaces or comments, upper case.
#pragma once

#include <cstdint>

#include "firmware_host/status.h"

namespace penrelief::fw {

// The longest dwell GRBL times: delay_sec counts 50 ms ticks in 16 bits, so a
// longer P would wrap on the device; here it is error:38 (value too large).
constexpr double kMaxDwellSeconds = 65535 * 0.050;
constexpr int kCoordSystems = 6;  // G54..G59 (GRBL's N_COORDINATE_SYSTEM)

enum class MotionMode : uint8_t {
  kSeek = 0,    // G0
  kLinear = 1,  // G1
  kCw = 2,      // G2
  kCcw = 3,     // G3
  kProbeToward,
  kProbeTowardNoError,
  kProbeAway,
  kProbeAwayNoError,
  kNone = 80  // G80
};

// What GRBL keeps in EEPROM besides settings: G54..G59, G28 and G30 (machine mm).
struct CoordData {
  double wcs[kCoordSystems][3] = {};
  double g28[3] = {0, 0, 0};
  double g30[3] = {0, 0, 0};
};

// The parser's modal state (GRBL's gc_state), in machine millimetres.
struct ModalState {
  MotionMode motion = MotionMode::kSeek;
  uint8_t plane = 0;  // 0 G17 (XY), 1 G18 (ZX), 2 G19 (YZ)
  bool inches = false;
  bool incremental = false;
  bool inverseTime = false;  // G93
  uint8_t coordSelect = 0;   // G54 + n
  bool toolLengthDynamic = false;
  bool spindleOn = false;  // M3 / M4 (on), M5
  bool spindleCcw = false;
  bool flood = false;  // M8 (accepted; a plotter has no coolant)
  double feedMmMin = 0;
  double spindleS = 0;
  uint8_t tool = 0;
  double coordSystem[3] = {0, 0, 0};  // the active G54..G59 offset
  double g92[3] = {0, 0, 0};          // G92 offset
  double toolLengthOffset = 0;        // G43.1 Z
  double position[3] = {0, 0, 0};     // the last target given to the planner
  // Machine = work + coordSystem + g92 (+ tool length on Z).
  double WorkOffset(int axis) const {
    return coordSystem[axis] + g92[axis] + (axis == 2 ? toolLengthOffset : 0);
  }
};

enum class NonModal : uint8_t {
  kNone,
  kDwell,         // G4
  kSetCoordData,  // G10 L2 / L20
  kGoHome0,       // G28
  kGoHome1,       // G30
  kSetHome0,      // G28.1
  kSetHome1,      // G30.1
  kAbsolute,      // G53
  kSetOffset,     // G92
  kResetOffset    // G92.1
};

enum class ProgramFlow : uint8_t { kRunning, kPaused, kCompleted };

// What one checked line asks for.
struct GcodeBlock {
  ModalState next;         // the modal state after the line
  bool penChange = false;  // spindle state or speed changed: sync, then move the pen
  NonModal nonModal = NonModal::kNone;
  double dwellSeconds = 0;
  int coordIndex = 0;          // G10: which system (0..5) gets coordValues
  double coordValues[3] = {};  // G10 values; G28/G30: the stored home
  bool intermediate = false;   // G28/G30 with axis words: go there first
  double intermediateTarget[3] = {};
  bool move = false;         // a motion with a target: line, arc or probe
  double target[3] = {};     // machine mm
  double arcOffset[3] = {};  // arc centre from the start (machine mm)
  double arcRadius = 0;
  bool clockwise = false;
  ProgramFlow flow = ProgramFlow::kRunning;
  bool jog = false;
  double jogFeedMmMin = 0;
  int32_t lineNumber = 0;
};

// Parses one cleaned line (upper case, no spaces or comments, not empty).
// `length` excludes any terminator. A jog line starts "$J=". Nothing in
// `state` is changed.
Status ParseGcodeLine(const char* line, int length, const ModalState& state,
                      const CoordData& coords, GcodeBlock* out);

// What a checked line stores in GRBL's EEPROM coordinate data (G10 L2/L20,
// G28.1, G30.1; `before` is the modal state the line was parsed against), as
// the executor applies it once the planner is synced.
void ApplyCoordData(const GcodeBlock& block, const ModalState& before, CoordData* coords);

// GRBL's read_float: [+-]digits[.digits], no exponent. Advances *pos; false
// when no digit was read.
bool ReadNumber(const char* line, int length, int* pos, double* value);

}  // namespace penrelief::fw
