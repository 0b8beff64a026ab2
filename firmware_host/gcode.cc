#include "firmware_host/gcode.h"

#include <cmath>

namespace penrelief::fw {
namespace {

constexpr double kMmPerInch = 25.4;
constexpr double kMaxLineNumber = 10000000;  // GRBL's MAX_LINE_NUMBER
constexpr double kMaxToolNumber = 255;       // GRBL's MAX_TOOL_NUMBER
// GRBL reads G, M and L numbers into 8 bits: anything larger names no command.
constexpr double kMaxCommandNumber = 255;

// Modal groups (GRBL's MODAL_GROUP_*), one command each per line.
enum Group : uint32_t {
  kGroupG0 = 1u << 0,    // G4 G10 G28 G28.1 G30 G30.1 G53 G92 G92.1
  kGroupG1 = 1u << 1,    // G0 G1 G2 G3 G38.x G80
  kGroupG2 = 1u << 2,    // G17 G18 G19
  kGroupG3 = 1u << 3,    // G90 G91
  kGroupG4 = 1u << 4,    // G91.1
  kGroupG5 = 1u << 5,    // G93 G94
  kGroupG6 = 1u << 6,    // G20 G21
  kGroupG7 = 1u << 7,    // G40
  kGroupG8 = 1u << 8,    // G43.1 G49
  kGroupG12 = 1u << 9,   // G54..G59
  kGroupG13 = 1u << 10,  // G61
  kGroupM4 = 1u << 11,   // M0 M1 M2 M30
  kGroupM7 = 1u << 12,   // M3 M4 M5
  kGroupM8 = 1u << 13,   // M8 M9
};

// Value words (GRBL's WORD_*).
enum WordIndex { kF, kI, kJ, kK, kL, kN, kP, kR, kS, kT, kX, kY, kZ, kWordCount };

enum class AxisCommand : uint8_t { kNone, kNonModal, kMotion, kToolLength };

uint32_t Bit(int w) {
  return 1u << w;
}

}  // namespace

// GRBL keeps 8 significant digits (MAX_INT_DIGITS, leading zeros counted);
// later digits only scale the value.
bool ReadNumber(const char* line, int length, int* pos, double* value) {
  int i = *pos;
  bool negative = false;
  if (i < length && (line[i] == '-' || line[i] == '+')) negative = line[i++] == '-';
  uint32_t digitsValue = 0;
  int exponent = 0, ndigit = 0;
  bool point = false;
  for (; i < length; ++i) {
    char c = line[i];
    if (c >= '0' && c <= '9') {
      ++ndigit;
      if (ndigit <= 8) {
        if (point) --exponent;
        digitsValue = digitsValue * 10 + static_cast<uint32_t>(c - '0');
      } else if (!point) {
        ++exponent;
      }
    } else if (c == '.' && !point) {
      point = true;
    } else {
      break;
    }
  }
  if (ndigit == 0) return false;
  double v = digitsValue;
  if (v != 0) v *= std::pow(10.0, exponent);
  *value = negative ? -v : v;
  *pos = i;
  return true;
}

Status ParseGcodeLine(const char* line, int length, const ModalState& state,
                      const CoordData& coords, GcodeBlock* out) {
  // Step 1: a fresh block on a copy of the modes.
  GcodeBlock b;
  b.next = state;
  ModalState& n = b.next;
  AxisCommand axisCommand = AxisCommand::kNone;
  uint32_t axisWords = 0, ijkWords = 0, groups = 0, words = 0;
  double v[kWordCount] = {};
  bool spindleWord = false;
  int pos = 0;
  if (length >= 3 && line[0] == '$') {
    b.jog = true;  // GRBL enforces G1 and G94 for a jog's checks
    n.motion = MotionMode::kLinear;
    n.inverseTime = false;
    pos = 3;
  }

  // Step 2: import every word; modal groups, repeats and negative values.
  while (pos < length) {
    char letter = line[pos++];
    if (letter < 'A' || letter > 'Z') return Status::kExpectedCommandLetter;
    double value = 0;
    if (!ReadNumber(line, length, &pos, &value)) return Status::kBadNumberFormat;
    if (letter == 'G' || letter == 'M') {
      // GRBL keeps the number in a uint8_t: past 255, or below 0 (wrapped), no command.
      if (!(value >= 0 && value <= kMaxCommandNumber)) return Status::kGcodeUnsupportedCommand;
      const double whole = std::trunc(value);
      const int code = static_cast<int>(whole);
      int mantissa = static_cast<int>(std::lround(100 * (value - whole)));
      uint32_t group = 0;
      if (letter == 'G') {
        switch (code) {
          case 10:
          case 28:
          case 30:
          case 92:
            if (mantissa == 0) {
              if (axisCommand != AxisCommand::kNone) return Status::kGcodeAxisCommandConflict;
              axisCommand = AxisCommand::kNonModal;
            }
            [[fallthrough]];
          case 4:
          case 53:
            group = kGroupG0;
            if (code == 28 || code == 30 || code == 92) {
              if (mantissa != 0 && mantissa != 10) return Status::kGcodeUnsupportedCommand;
              if (code == 28) b.nonModal = mantissa ? NonModal::kSetHome0 : NonModal::kGoHome0;
              if (code == 30) b.nonModal = mantissa ? NonModal::kSetHome1 : NonModal::kGoHome1;
              if (code == 92) b.nonModal = mantissa ? NonModal::kResetOffset : NonModal::kSetOffset;
              mantissa = 0;
            } else {
              b.nonModal = code == 4    ? NonModal::kDwell
                           : code == 10 ? NonModal::kSetCoordData
                                        : NonModal::kAbsolute;
            }
            break;
          case 0:
          case 1:
          case 2:
          case 3:
          case 38:
            if (axisCommand != AxisCommand::kNone) return Status::kGcodeAxisCommandConflict;
            axisCommand = AxisCommand::kMotion;
            [[fallthrough]];
          case 80:
            group = kGroupG1;
            if (code == 38) {
              if (mantissa != 20 && mantissa != 30 && mantissa != 40 && mantissa != 50)
                return Status::kGcodeUnsupportedCommand;
              n.motion = mantissa == 20   ? MotionMode::kProbeToward
                         : mantissa == 30 ? MotionMode::kProbeTowardNoError
                         : mantissa == 40 ? MotionMode::kProbeAway
                                          : MotionMode::kProbeAwayNoError;
              mantissa = 0;
            } else {
              n.motion = static_cast<MotionMode>(code);
            }
            break;
          case 17:
          case 18:
          case 19:
            group = kGroupG2;
            n.plane = static_cast<uint8_t>(code - 17);
            break;
          case 90:
          case 91:
            if (mantissa == 0) {
              group = kGroupG3;
              n.incremental = code == 91;
            } else {
              group = kGroupG4;  // G91.1: arc offsets are incremental anyway
              if (mantissa != 10 || code == 90) return Status::kGcodeUnsupportedCommand;
              mantissa = 0;
            }
            break;
          case 93:
          case 94:
            group = kGroupG5;
            n.inverseTime = code == 93;
            break;
          case 20:
          case 21:
            group = kGroupG6;
            n.inches = code == 20;
            break;
          case 40:
            group = kGroupG7;
            break;
          case 43:
          case 49:
            group = kGroupG8;
            if (axisCommand != AxisCommand::kNone) return Status::kGcodeAxisCommandConflict;
            axisCommand = AxisCommand::kToolLength;
            if (code == 49) {
              n.toolLengthDynamic = false;
            } else if (mantissa == 10) {
              n.toolLengthDynamic = true;
            } else {
              return Status::kGcodeUnsupportedCommand;
            }
            mantissa = 0;
            break;
          case 54:
          case 55:
          case 56:
          case 57:
          case 58:
          case 59:
            group = kGroupG12;
            n.coordSelect = static_cast<uint8_t>(code - 54);
            break;
          case 61:
            group = kGroupG13;
            if (mantissa != 0) return Status::kGcodeUnsupportedCommand;
            break;
          default:
            return Status::kGcodeUnsupportedCommand;
        }
        if (mantissa > 0) return Status::kGcodeCommandValueNotInteger;
      } else {
        if (mantissa > 0) return Status::kGcodeCommandValueNotInteger;
        switch (code) {
          case 0:
          case 1:
          case 2:
          case 30:
            group = kGroupM4;
            if (code == 0) b.flow = ProgramFlow::kPaused;
            if (code == 2 || code == 30) b.flow = ProgramFlow::kCompleted;
            break;
          case 3:
          case 4:
          case 5:
            group = kGroupM7;
            spindleWord = true;
            n.spindleOn = code != 5;
            n.spindleCcw = code == 4;
            break;
          case 8:
          case 9:
            group = kGroupM8;
            n.flood = code == 8;
            break;
          default:
            return Status::kGcodeUnsupportedCommand;
        }
      }
      if (groups & group) return Status::kGcodeModalGroupViolation;
      groups |= group;
      continue;
    }
    int w = -1;
    switch (letter) {
      case 'F':
        w = kF;
        break;
      case 'I':
        w = kI;
        ijkWords |= 1;
        break;
      case 'J':
        w = kJ;
        ijkWords |= 2;
        break;
      case 'K':
        w = kK;
        ijkWords |= 4;
        break;
      case 'L':
        w = kL;
        break;
      case 'N':
        w = kN;
        break;
      case 'P':
        w = kP;
        break;
      case 'R':
        w = kR;
        break;
      case 'S':
        w = kS;
        break;
      case 'T':
        w = kT;
        if (value > kMaxToolNumber) return Status::kGcodeMaxValueExceeded;
        break;
      case 'X':
        w = kX;
        axisWords |= 1;
        break;
      case 'Y':
        w = kY;
        axisWords |= 2;
        break;
      case 'Z':
        w = kZ;
        axisWords |= 4;
        break;
      default:
        return Status::kGcodeUnsupportedCommand;
    }
    if (words & Bit(w)) return Status::kGcodeWordRepeated;
    if ((Bit(w) & (Bit(kF) | Bit(kN) | Bit(kP) | Bit(kT) | Bit(kS))) && value < 0)
      return Status::kNegativeValue;
    words |= Bit(w);
    v[w] = value;
  }

  // Step 3: error-check the whole block, in gc_execute_line's order.
  if (axisWords && axisCommand == AxisCommand::kNone) axisCommand = AxisCommand::kMotion;
  if (words & Bit(kN)) {
    if (v[kN] > kMaxLineNumber) return Status::kGcodeInvalidLineNumber;
    b.lineNumber = static_cast<int32_t>(v[kN]);
  }
  // [2, 3] Feed rate mode and feed rate.
  double feed = v[kF];
  if (b.jog) {
    if (!(words & Bit(kF))) return Status::kGcodeUndefinedFeedRate;
    if (n.inches) feed *= kMmPerInch;
  } else if (n.inverseTime) {
    if (axisCommand == AxisCommand::kMotion && n.motion != MotionMode::kNone &&
        n.motion != MotionMode::kSeek && !(words & Bit(kF)))
      return Status::kGcodeUndefinedFeedRate;
  } else if (!state.inverseTime) {
    if (words & Bit(kF)) {
      if (n.inches) feed *= kMmPerInch;
    } else {
      feed = state.feedMmMin;
    }
  }
  n.feedMmMin = feed;
  // [4] Spindle speed.
  if (words & Bit(kS)) n.spindleS = v[kS];
  // [10] Dwell.
  if (b.nonModal == NonModal::kDwell) {
    if (!(words & Bit(kP))) return Status::kGcodeValueWordMissing;
    if (v[kP] > kMaxDwellSeconds) return Status::kGcodeMaxValueExceeded;
    b.dwellSeconds = v[kP];
    words &= ~Bit(kP);
  }
  // [11] Plane.
  int axis0 = 0, axis1 = 1;
  if (n.plane == 1) axis0 = 2, axis1 = 0;
  if (n.plane == 2) axis0 = 1, axis1 = 2;
  // [12] Units.
  double xyz[3] = {v[kX], v[kY], v[kZ]};
  double ijk[3] = {v[kI], v[kJ], v[kK]};
  if (n.inches)
    for (int i = 0; i < 3; ++i)
      if (axisWords & (1u << i)) xyz[i] *= kMmPerInch;
  // [14] Tool length offset: G43.1 takes Z only.
  if (axisCommand == AxisCommand::kToolLength && n.toolLengthDynamic && axisWords != 4u)
    return Status::kGcodeG43DynamicAxisError;
  // [15] Coordinate system.
  double blockCoord[3];
  for (int i = 0; i < 3; ++i) blockCoord[i] = state.coordSystem[i];
  if ((groups & kGroupG12) && n.coordSelect != state.coordSelect)
    for (int i = 0; i < 3; ++i) blockCoord[i] = coords.wcs[n.coordSelect][i];
  // [19] Non-modal actions.
  switch (b.nonModal) {
    case NonModal::kSetCoordData: {
      if (!axisWords) return Status::kGcodeNoAxisWords;
      if (!(words & (Bit(kP) | Bit(kL)))) return Status::kGcodeValueWordMissing;
      if (!(v[kP] <= kCoordSystems)) return Status::kGcodeUnsupportedCoordSys;
      int select = static_cast<int>(std::trunc(v[kP]));
      const double l = std::trunc(v[kL]);
      if (l != 20) {
        if (l != 2 || (words & Bit(kR))) return Status::kGcodeUnsupportedCommand;
      }
      words &= ~(Bit(kL) | Bit(kP));
      b.coordIndex = select > 0 ? select - 1 : n.coordSelect;
      for (int i = 0; i < 3; ++i) {
        b.coordValues[i] = coords.wcs[b.coordIndex][i];
        if (!(axisWords & (1u << i))) continue;
        if (l == 20) {
          b.coordValues[i] = state.position[i] - state.g92[i] - xyz[i];
          if (i == 2) b.coordValues[i] -= state.toolLengthOffset;
        } else {
          b.coordValues[i] = xyz[i];
        }
      }
      break;
    }
    case NonModal::kSetOffset:
      if (!axisWords) return Status::kGcodeNoAxisWords;
      for (int i = 0; i < 3; ++i) {
        if (axisWords & (1u << i)) {
          xyz[i] = state.position[i] - blockCoord[i] - xyz[i];
          if (i == 2) xyz[i] -= state.toolLengthOffset;
        } else {
          xyz[i] = state.g92[i];
        }
      }
      break;
    default:
      if (axisCommand != AxisCommand::kToolLength && axisWords) {
        for (int i = 0; i < 3; ++i) {
          if (!(axisWords & (1u << i))) {
            xyz[i] = state.position[i];
          } else if (b.nonModal != NonModal::kAbsolute) {
            if (!n.incremental) {
              xyz[i] += blockCoord[i] + state.g92[i];
              if (i == 2) xyz[i] += state.toolLengthOffset;
            } else {
              xyz[i] += state.position[i];
            }
          }
        }
      }
      if (b.nonModal == NonModal::kGoHome0 || b.nonModal == NonModal::kGoHome1) {
        const double* home = b.nonModal == NonModal::kGoHome0 ? coords.g28 : coords.g30;
        for (int i = 0; i < 3; ++i) b.coordValues[i] = home[i];
        if (axisWords) {
          for (int i = 0; i < 3; ++i)
            if (!(axisWords & (1u << i))) b.coordValues[i] = state.position[i];
          b.intermediate = true;
          for (int i = 0; i < 3; ++i) b.intermediateTarget[i] = xyz[i];
        } else {
          axisCommand = AxisCommand::kNone;
        }
      } else if (b.nonModal == NonModal::kAbsolute) {
        if (n.motion != MotionMode::kSeek && n.motion != MotionMode::kLinear)
          return Status::kGcodeG53InvalidMotionMode;
      }
      break;
  }
  // [20] Motion modes.
  if (n.motion == MotionMode::kNone) {
    if (axisWords) return Status::kGcodeAxisWordsExist;
  } else if (axisCommand == AxisCommand::kMotion) {
    if (n.motion == MotionMode::kSeek) {
      if (!axisWords) axisCommand = AxisCommand::kNone;
    } else {
      if (n.feedMmMin == 0.0) return Status::kGcodeUndefinedFeedRate;
      switch (n.motion) {
        case MotionMode::kLinear:
          if (!axisWords) axisCommand = AxisCommand::kNone;
          break;
        case MotionMode::kCw:
        case MotionMode::kCcw: {
          b.clockwise = n.motion == MotionMode::kCw;
          if (!axisWords) return Status::kGcodeNoAxisWords;
          if (!(axisWords & ((1u << axis0) | (1u << axis1))))
            return Status::kGcodeNoAxisWordsInPlane;
          double x = xyz[axis0] - state.position[axis0];
          double y = xyz[axis1] - state.position[axis1];
          if (words & Bit(kR)) {
            words &= ~Bit(kR);
            if (xyz[0] == state.position[0] && xyz[1] == state.position[1] &&
                xyz[2] == state.position[2])
              return Status::kGcodeInvalidTarget;
            // End over the start in the plane (a pure helix): no centre
            // follows from R. GRBL divides by zero here and plans NaNs.
            if (x == 0 && y == 0) return Status::kGcodeInvalidTarget;
            double r = v[kR] * (n.inches ? kMmPerInch : 1.0);
            double h = 4.0 * r * r - x * x - y * y;
            if (h < 0) return Status::kGcodeArcRadiusError;
            h = -std::sqrt(h) / std::hypot(x, y);  // -(h * 2 / d)
            if (n.motion == MotionMode::kCcw) h = -h;
            if (r < 0) {  // negative R: the arc over 180 degrees
              h = -h;
              r = -r;
            }
            b.arcOffset[axis0] = 0.5 * (x - y * h);
            b.arcOffset[axis1] = 0.5 * (y + x * h);
            b.arcRadius = r;
          } else {
            if (!(ijkWords & ((1u << axis0) | (1u << axis1))))
              return Status::kGcodeNoOffsetsInPlane;
            words &= ~(Bit(kI) | Bit(kJ) | Bit(kK));
            for (int i = 0; i < 3; ++i)
              b.arcOffset[i] = (ijkWords & (1u << i)) ? ijk[i] * (n.inches ? kMmPerInch : 1.0) : 0;
            x -= b.arcOffset[axis0];
            y -= b.arcOffset[axis1];
            double targetR = std::hypot(x, y);
            b.arcRadius = std::hypot(b.arcOffset[axis0], b.arcOffset[axis1]);
            double deltaR = std::fabs(targetR - b.arcRadius);
            if (deltaR > 0.005 && (deltaR > 0.5 || deltaR > 0.001 * b.arcRadius))
              return Status::kGcodeInvalidTarget;
          }
          break;
        }
        default:  // G38.x
          if (!axisWords) return Status::kGcodeNoAxisWords;
          if (xyz[0] == state.position[0] && xyz[1] == state.position[1] &&
              xyz[2] == state.position[2])
            return Status::kGcodeInvalidTarget;
          break;
      }
    }
  }
  const bool hasTool = words & Bit(kT);
  // [0] Unused words.
  words &= b.jog ? ~(Bit(kN) | Bit(kF)) : ~(Bit(kN) | Bit(kF) | Bit(kS) | Bit(kT));
  if (axisCommand != AxisCommand::kNone) words &= ~(Bit(kX) | Bit(kY) | Bit(kZ));
  if (words) return Status::kGcodeUnusedWords;
  if (b.jog) {
    if (groups & ~(kGroupG3 | kGroupG6 | kGroupG0)) return Status::kInvalidJogCommand;
    if (b.nonModal != NonModal::kAbsolute && b.nonModal != NonModal::kNone)
      return Status::kInvalidJogCommand;
  }

  // Step 4: the new modal state and what to execute, in GRBL's order.
  if (hasTool) n.tool = static_cast<uint8_t>(v[kT]);
  if (groups & kGroupG12)
    for (int i = 0; i < 3; ++i) n.coordSystem[i] = blockCoord[i];
  b.penChange = spindleWord ? (n.spindleOn != state.spindleOn ||
                               (n.spindleOn && n.spindleS != state.spindleS))
                            : (state.spindleOn && n.spindleS != state.spindleS);
  if (axisCommand == AxisCommand::kToolLength) {
    n.toolLengthOffset = n.toolLengthDynamic ? xyz[2] : 0;
  }
  if (b.nonModal == NonModal::kSetOffset)
    for (int i = 0; i < 3; ++i) n.g92[i] = xyz[i];
  if (b.nonModal == NonModal::kResetOffset)
    for (int i = 0; i < 3; ++i) n.g92[i] = 0;
  if (b.nonModal == NonModal::kSetCoordData && b.coordIndex == n.coordSelect)
    for (int i = 0; i < 3; ++i) n.coordSystem[i] = b.coordValues[i];
  if (b.nonModal == NonModal::kGoHome0 || b.nonModal == NonModal::kGoHome1) {
    for (int i = 0; i < 3; ++i) n.position[i] = b.coordValues[i];
  }
  if (n.motion != MotionMode::kNone && axisCommand == AxisCommand::kMotion) {
    b.move = true;
    for (int i = 0; i < 3; ++i) b.target[i] = xyz[i];
    for (int i = 0; i < 3; ++i) n.position[i] = xyz[i];
  }
  if (b.jog) {
    // A jog changes no modes; only the parser's position follows it.
    ModalState kept = state;
    for (int i = 0; i < 3; ++i) kept.position[i] = n.position[i];
    b.next = kept;
    b.jogFeedMmMin = feed;
    b.penChange = false;
  }
  if (b.flow == ProgramFlow::kCompleted) {
    // GRBL 1.1 program end: G1 G17 G90 G94 G54 M5 M9; offsets, units, F and S stay.
    n.motion = MotionMode::kLinear;
    n.plane = 0;
    n.incremental = false;
    n.inverseTime = false;
    n.coordSelect = 0;
    for (int i = 0; i < 3; ++i) n.coordSystem[i] = coords.wcs[0][i];
    if (n.spindleOn) b.penChange = true;
    n.spindleOn = n.spindleCcw = false;
    n.flood = false;
  }
  *out = b;
  return Status::kOk;
}

}  // namespace penrelief::fw
