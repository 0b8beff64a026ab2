// The G-code line parser, after GRBL 1.1's gcode.c: a line is parsed and
// checked completely against the modal state before anything changes, and
// the result says what to execute in GRBL's order (pen, dwell, units, G92,
// motion, program end). Lines arrive without spaces or comments, upper case.
#pragma once

#include <cstdint>

#include "firmware_host/status.h"

namespace penrelief::fw {

// The parser's modal state (GRBL's gc_state), in machine millimetres.
struct ModalState {
  bool rapid = true;               // motion mode: G0 (true) or G1
  bool inches = false;             // G20 / G21
  bool incremental = false;        // G91 / G90
  bool spindleOn = false;          // M3 / M5
  double feedMmMin = 0;            // F, converted to mm/min
  double spindleS = 0;             // S
  double g92[3] = {0, 0, 0};       // G92 offset: machine = work + offset
  double position[3] = {0, 0, 0};  // the last target given to the planner
};

// The longest dwell GRBL times: delay_sec counts 50 ms ticks in 16 bits, so a
// longer P would wrap on the device; here it is error:38 (value too large).
constexpr double kMaxDwellSeconds = 65535 * 0.050;

// What one checked line asks for.
struct GcodeBlock {
  ModalState next;         // the modal state after the line
  bool penChange = false;  // M3/M4/M5 or S changed while on: sync, then move the pen
  bool dwell = false;      // G4: sync, then wait dwellSeconds
  double dwellSeconds = 0;
  bool move = false;        // G0/G1 with axis words: plan a line to next.position
  bool programEnd = false;  // M2/M30: sync, then reset the modal state
  int32_t lineNumber = -1;  // N, when given
};

// Parses one cleaned line (upper case, no spaces or comments, not empty).
// `length` excludes any terminator. Nothing in `state` is changed.
Status ParseGcodeLine(const char* line, int length, const ModalState& state, GcodeBlock* out);

// GRBL's read_float: [+-]digits[.digits], no exponent. Advances *pos; false
// when no digit was read.
bool ReadNumber(const char* line, int length, int* pos, double* value);

}  // namespace penrelief::fw
