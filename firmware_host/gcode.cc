#include "firmware_host/gcode.h"

#include <cmath>

namespace penrelief::fw {
namespace {

constexpr double kMmPerInch = 25.4;
constexpr double kMaxLineNumber = 10000000;  // GRBL's MAX_LINE_NUMBER
// GRBL reads G and M numbers into 8 bits: anything larger names no command.
constexpr double kMaxCommandNumber = 255;

// Modal groups a line may name once each (GRBL's modal_group bits).
enum Group : uint32_t {
  kNonModal = 1u << 0,  // G4 G92
  kMotion = 1u << 1,    // G0 G1
  kPlane = 1u << 2,     // G17
  kDistance = 1u << 3,  // G90 G91
  kFeedMode = 1u << 4,  // G94
  kUnits = 1u << 5,     // G20 G21
  kCoord = 1u << 6,     // G54
  kStopping = 1u << 7,  // M2 M30
  kSpindle = 1u << 8,   // M3 M4 M5
};

// Value words (GRBL's word bits).
enum Word : uint32_t {
  kF = 1u << 0,
  kN = 1u << 1,
  kP = 1u << 2,
  kS = 1u << 3,
  kX = 1u << 4,
  kY = 1u << 5,
  kZ = 1u << 6,
};

}  // namespace

bool ReadNumber(const char* line, int length, int* pos, double* value) {
  int i = *pos;
  bool negative = false;
  if (i < length && (line[i] == '-' || line[i] == '+')) negative = line[i++] == '-';
  double intPart = 0, frac = 0, scale = 1;
  bool digits = false, point = false;
  for (; i < length; ++i) {
    char c = line[i];
    if (c >= '0' && c <= '9') {
      digits = true;
      if (point) {
        scale *= 0.1;
        frac += (c - '0') * scale;
      } else {
        intPart = intPart * 10 + (c - '0');
      }
    } else if (c == '.' && !point) {
      point = true;
    } else {
      break;
    }
  }
  if (!digits) return false;
  *value = negative ? -(intPart + frac) : intPart + frac;
  *pos = i;
  return true;
}

Status ParseGcodeLine(const char* line, int length, const ModalState& state, GcodeBlock* out) {
  GcodeBlock b;
  b.next = state;
  ModalState& n = b.next;
  uint32_t groups = 0, words = 0;
  double values[7] = {0, 0, 0, 0, 0, 0, 0};  // F N P S X Y Z
  bool nonModalG4 = false, nonModalG92 = false, motionWord = false;
  bool spindleWord = false, spindleOn = state.spindleOn;
  bool units = state.inches;

  // Step 1 (GRBL: parse words): every word once, every group once.
  int pos = 0;
  while (pos < length) {
    char letter = line[pos++];
    if (letter < 'A' || letter > 'Z') return Status::kExpectedCommandLetter;
    double value = 0;
    if (!ReadNumber(line, length, &pos, &value)) return Status::kBadNumberFormat;
    if (letter == 'G' || letter == 'M') {
      if (!(value <= kMaxCommandNumber)) return Status::kGcodeUnsupportedCommand;
      double whole = std::trunc(value);
      bool integer = std::fabs(value - whole) < 1e-6;
      int code = static_cast<int>(whole);
      uint32_t group = 0;
      if (letter == 'G') {
        switch (code) {
          case 0:
          case 1:
            group = kMotion;
            motionWord = true;
            n.rapid = code == 0;
            break;
          case 4:
          case 92:
            group = kNonModal;
            (code == 4 ? nonModalG4 : nonModalG92) = true;
            break;
          case 17:
            group = kPlane;
            break;
          case 20:
          case 21:
            group = kUnits;
            units = code == 20;
            break;
          case 54:
            group = kCoord;
            break;
          case 90:
          case 91:
            group = kDistance;
            n.incremental = code == 91;
            break;
          case 94:
            group = kFeedMode;
            break;
          default:
            return Status::kGcodeUnsupportedCommand;
        }
      } else {
        switch (code) {
          case 2:
          case 30:
            group = kStopping;
            b.programEnd = true;
            break;
          case 3:
          case 4:
          case 5:
            group = kSpindle;
            spindleWord = true;
            spindleOn = code != 5;
            break;
          default:
            return Status::kGcodeUnsupportedCommand;
        }
      }
      if (!integer) return Status::kGcodeCommandValueNotInteger;
      if (groups & group) return Status::kGcodeModalGroupViolation;
      groups |= group;
      continue;
    }
    int index = -1;
    switch (letter) {
      case 'F':
        index = 0;
        break;
      case 'N':
        index = 1;
        break;
      case 'P':
        index = 2;
        break;
      case 'S':
        index = 3;
        break;
      case 'X':
        index = 4;
        break;
      case 'Y':
        index = 5;
        break;
      case 'Z':
        index = 6;
        break;
      default:
        return Status::kGcodeUnsupportedCommand;
    }
    uint32_t bit = 1u << index;
    if (words & bit) return Status::kGcodeWordRepeated;
    if ((bit & (kF | kN | kP | kS)) && value < 0) return Status::kNegativeValue;
    words |= bit;
    values[index] = value;
  }

  // Step 2 (GRBL: error-check the whole block).
  const uint32_t axisWords = words & (kX | kY | kZ);
  if (words & kN) {
    if (values[1] > kMaxLineNumber) return Status::kGcodeInvalidLineNumber;
    b.lineNumber = static_cast<int32_t>(values[1]);
  }
  if (nonModalG92 && motionWord) return Status::kGcodeAxisCommandConflict;
  if (nonModalG92 && !axisWords) return Status::kGcodeNoAxisWords;
  if (nonModalG4 && !(words & kP)) return Status::kGcodeValueWordMissing;
  if (nonModalG4 && values[2] > kMaxDwellSeconds) return Status::kGcodeMaxValueExceeded;
  if (nonModalG4 && axisWords) return Status::kGcodeAxisCommandConflict;
  if ((words & kP) && !nonModalG4) return Status::kGcodeUnusedWords;
  const double unitScale = units ? kMmPerInch : 1.0;
  if (words & kF) n.feedMmMin = values[0] * unitScale;
  const bool moving = axisWords && !nonModalG92;
  if (moving && !n.rapid && n.feedMmMin <= 0) return Status::kGcodeUndefinedFeedRate;

  // Step 3: the new modal state and what to execute.
  if (words & kS) n.spindleS = values[3];
  n.spindleOn = spindleOn;
  n.inches = units;
  // GRBL syncs the spindle (here the pen) only when its state or speed changes.
  b.penChange = spindleWord &&
                (n.spindleOn != state.spindleOn || (n.spindleOn && n.spindleS != state.spindleS));
  if (!spindleWord && state.spindleOn && n.spindleS != state.spindleS) b.penChange = true;
  if (nonModalG4) {
    b.dwell = true;
    b.dwellSeconds = values[2];
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (!(axisWords & (kX << axis))) continue;
    double v = values[4 + axis] * unitScale;
    if (nonModalG92) {
      n.g92[axis] = state.position[axis] - v;
    } else {
      n.position[axis] = n.incremental ? state.position[axis] + v : v + state.g92[axis];
    }
  }
  b.move = moving;
  if (b.programEnd) {
    // GRBL 1.1 program end: G1 G17 G90 G94 G54 M5 M9; offsets and units stay.
    n.rapid = false;
    n.incremental = false;
    if (n.spindleOn) b.penChange = true;
    n.spindleOn = false;
  }
  *out = b;
  return Status::kOk;
}

}  // namespace penrelief::fw
