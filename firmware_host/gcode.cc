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

namespace {

// One line on its way through gc_execute_line: the block being built, the
// words as imported (step 2) and what the checks resolve them to (step 3).
struct LineParse {
  LineParse(const ModalState& s, const CoordData& c) : state(s), coords(c) { b.next = s; }
  const ModalState& state;
  const CoordData& coords;
  GcodeBlock b;
  AxisCommand axisCommand = AxisCommand::kNone;
  uint32_t axisWords = 0, ijkWords = 0, groups = 0, words = 0;
  double v[kWordCount] = {};
  bool spindleWord = false;
  double feed = 0;
  int axis0 = 0, axis1 = 1;  // the plane's axes
  double xyz[3] = {}, ijk[3] = {}, blockCoord[3] = {};
  bool hasTool = false;
};

// A command that takes the axis words (G10 G28 G30 G92, motion, G43.1 G49):
// one per line.
Status ClaimAxisCommand(LineParse& p, AxisCommand command) {
  if (p.axisCommand != AxisCommand::kNone) return Status::kGcodeAxisCommandConflict;
  p.axisCommand = command;
  return Status::kOk;
}

// Group 0, the non-modal G commands: G4 G10 G28 G28.1 G30 G30.1 G53 G92 G92.1.
Status ImportNonModal(LineParse& p, int code, int* mantissa) {
  GcodeBlock& b = p.b;
  if ((code == 10 || code == 28 || code == 30 || code == 92) && *mantissa == 0) {
    if (Status s = ClaimAxisCommand(p, AxisCommand::kNonModal); s != Status::kOk) return s;
  }
  if (code == 28 || code == 30 || code == 92) {
    if (*mantissa != 0 && *mantissa != 10) return Status::kGcodeUnsupportedCommand;
    if (code == 28) b.nonModal = *mantissa ? NonModal::kSetHome0 : NonModal::kGoHome0;
    if (code == 30) b.nonModal = *mantissa ? NonModal::kSetHome1 : NonModal::kGoHome1;
    if (code == 92) b.nonModal = *mantissa ? NonModal::kResetOffset : NonModal::kSetOffset;
    *mantissa = 0;
  } else {
    b.nonModal = code == 4    ? NonModal::kDwell
                 : code == 10 ? NonModal::kSetCoordData
                              : NonModal::kAbsolute;
  }
  return Status::kOk;
}

// Group 1, motion: G0 G1 G2 G3 G38.2-G38.5 G80.
Status ImportMotion(LineParse& p, int code, int* mantissa) {
  ModalState& n = p.b.next;
  if (code != 80) {
    if (Status s = ClaimAxisCommand(p, AxisCommand::kMotion); s != Status::kOk) return s;
  }
  if (code == 38) {
    const int m = *mantissa;
    if (m != 20 && m != 30 && m != 40 && m != 50) return Status::kGcodeUnsupportedCommand;
    n.motion = m == 20   ? MotionMode::kProbeToward
               : m == 30 ? MotionMode::kProbeTowardNoError
               : m == 40 ? MotionMode::kProbeAway
                         : MotionMode::kProbeAwayNoError;
    *mantissa = 0;
  } else {
    n.motion = static_cast<MotionMode>(code);
  }
  return Status::kOk;
}

// Every other G: plane, distance, feed mode, units, cutter and tool length,
// coordinate system, path control. Sets the command's modal group.
Status ImportModalG(LineParse& p, int code, int* mantissa, uint32_t* group) {
  ModalState& n = p.b.next;
  switch (code) {
    case 17:
    case 18:
    case 19:
      *group = kGroupG2;
      n.plane = static_cast<uint8_t>(code - 17);
      return Status::kOk;
    case 90:
    case 91:
      if (*mantissa == 0) {
        *group = kGroupG3;
        n.incremental = code == 91;
        return Status::kOk;
      }
      *group = kGroupG4;  // G91.1: arc offsets are incremental anyway
      if (*mantissa != 10 || code == 90) return Status::kGcodeUnsupportedCommand;
      *mantissa = 0;
      return Status::kOk;
    case 93:
    case 94:
      *group = kGroupG5;
      n.inverseTime = code == 93;
      return Status::kOk;
    case 20:
    case 21:
      *group = kGroupG6;
      n.inches = code == 20;
      return Status::kOk;
    case 40:
      *group = kGroupG7;
      return Status::kOk;
    case 43:
    case 49:
      *group = kGroupG8;
      if (Status s = ClaimAxisCommand(p, AxisCommand::kToolLength); s != Status::kOk) return s;
      if (code == 43 && *mantissa != 10) return Status::kGcodeUnsupportedCommand;
      n.toolLengthDynamic = code == 43;
      *mantissa = 0;
      return Status::kOk;
    case 61:
      *group = kGroupG13;
      return *mantissa != 0 ? Status::kGcodeUnsupportedCommand : Status::kOk;
    default:
      if (code < 54 || code > 59) return Status::kGcodeUnsupportedCommand;
      *group = kGroupG12;
      n.coordSelect = static_cast<uint8_t>(code - 54);
      return Status::kOk;
  }
}

Status ImportG(LineParse& p, int code, int mantissa, uint32_t* group) {
  Status s = Status::kOk;
  if (code == 4 || code == 10 || code == 28 || code == 30 || code == 53 || code == 92) {
    *group = kGroupG0;
    s = ImportNonModal(p, code, &mantissa);
  } else if (code <= 3 || code == 38 || code == 80) {
    *group = kGroupG1;
    s = ImportMotion(p, code, &mantissa);
  } else {
    s = ImportModalG(p, code, &mantissa, group);
  }
  if (s != Status::kOk) return s;
  return mantissa > 0 ? Status::kGcodeCommandValueNotInteger : Status::kOk;
}

Status ImportM(LineParse& p, int code, int mantissa, uint32_t* group) {
  if (mantissa > 0) return Status::kGcodeCommandValueNotInteger;
  ModalState& n = p.b.next;
  switch (code) {
    case 0:
    case 1:
    case 2:
    case 30:
      *group = kGroupM4;
      if (code == 0) p.b.flow = ProgramFlow::kPaused;
      if (code == 2 || code == 30) p.b.flow = ProgramFlow::kCompleted;
      return Status::kOk;
    case 3:
    case 4:
    case 5:
      *group = kGroupM7;
      p.spindleWord = true;
      n.spindleOn = code != 5;
      n.spindleCcw = code == 4;
      return Status::kOk;
    case 8:
    case 9:
      *group = kGroupM8;
      n.flood = code == 8;
      return Status::kOk;
    default:
      return Status::kGcodeUnsupportedCommand;
  }
}

// A G or M word: its command number, then one command per modal group.
Status ImportCommand(LineParse& p, char letter, double value) {
  // GRBL keeps the number in a uint8_t: past 255, or below 0 (wrapped), no command.
  if (!(value >= 0 && value <= kMaxCommandNumber)) return Status::kGcodeUnsupportedCommand;
  const double whole = std::trunc(value);
  const int code = static_cast<int>(whole);
  const int mantissa = static_cast<int>(std::lround(100 * (value - whole)));
  uint32_t group = 0;
  Status s =
      letter == 'G' ? ImportG(p, code, mantissa, &group) : ImportM(p, code, mantissa, &group);
  if (s != Status::kOk) return s;
  if (p.groups & group) return Status::kGcodeModalGroupViolation;
  p.groups |= group;
  return Status::kOk;
}

// A value word (F I J K L N P R S T X Y Z): repeats and negative values.
Status ImportValue(LineParse& p, char letter, double value) {
  static constexpr char kLetters[kWordCount + 1] = "FIJKLNPRSTXYZ";
  int w = 0;
  while (w < kWordCount && kLetters[w] != letter) ++w;
  if (w == kWordCount) return Status::kGcodeUnsupportedCommand;
  if (w == kT && value > kMaxToolNumber) return Status::kGcodeMaxValueExceeded;
  if (w >= kI && w <= kK) p.ijkWords |= 1u << (w - kI);
  if (w >= kX) p.axisWords |= 1u << (w - kX);
  if (p.words & Bit(w)) return Status::kGcodeWordRepeated;
  if ((Bit(w) & (Bit(kF) | Bit(kN) | Bit(kP) | Bit(kT) | Bit(kS))) && value < 0)
    return Status::kNegativeValue;
  p.words |= Bit(w);
  p.v[w] = value;
  return Status::kOk;
}

// Step 2: import every word; modal groups, repeats and negative values.
Status ImportWords(LineParse& p, const char* line, int length, int pos) {
  while (pos < length) {
    char letter = line[pos++];
    if (letter < 'A' || letter > 'Z') return Status::kExpectedCommandLetter;
    double value = 0;
    if (!ReadNumber(line, length, &pos, &value)) return Status::kBadNumberFormat;
    Status s = letter == 'G' || letter == 'M' ? ImportCommand(p, letter, value)
                                              : ImportValue(p, letter, value);
    if (s != Status::kOk) return s;
  }
  return Status::kOk;
}

// Step 3 [1]-[15]: line number, feed rate, spindle speed, dwell, plane,
// units, tool length and coordinate system.
Status CheckModes(LineParse& p) {
  GcodeBlock& b = p.b;
  ModalState& n = b.next;
  const ModalState& state = p.state;
  if (p.axisWords && p.axisCommand == AxisCommand::kNone) p.axisCommand = AxisCommand::kMotion;
  if (p.words & Bit(kN)) {
    if (p.v[kN] > kMaxLineNumber) return Status::kGcodeInvalidLineNumber;
    b.lineNumber = static_cast<int32_t>(p.v[kN]);
  }
  // [2, 3] Feed rate mode and feed rate.
  p.feed = p.v[kF];
  if (b.jog) {
    if (!(p.words & Bit(kF))) return Status::kGcodeUndefinedFeedRate;
    if (n.inches) p.feed *= kMmPerInch;
  } else if (n.inverseTime) {
    if (p.axisCommand == AxisCommand::kMotion && n.motion != MotionMode::kNone &&
        n.motion != MotionMode::kSeek && !(p.words & Bit(kF)))
      return Status::kGcodeUndefinedFeedRate;
  } else if (!state.inverseTime) {
    if (p.words & Bit(kF)) {
      if (n.inches) p.feed *= kMmPerInch;
    } else {
      p.feed = state.feedMmMin;
    }
  }
  n.feedMmMin = p.feed;
  // [4] Spindle speed.
  if (p.words & Bit(kS)) n.spindleS = p.v[kS];
  // [10] Dwell.
  if (b.nonModal == NonModal::kDwell) {
    if (!(p.words & Bit(kP))) return Status::kGcodeValueWordMissing;
    if (p.v[kP] > kMaxDwellSeconds) return Status::kGcodeMaxValueExceeded;
    b.dwellSeconds = p.v[kP];
    p.words &= ~Bit(kP);
  }
  // [11] Plane.
  if (n.plane == 1) p.axis0 = 2, p.axis1 = 0;
  if (n.plane == 2) p.axis0 = 1, p.axis1 = 2;
  // [12] Units.
  for (int i = 0; i < 3; ++i) {
    p.xyz[i] = p.v[kX + i];
    p.ijk[i] = p.v[kI + i];
    if (n.inches && (p.axisWords & (1u << i))) p.xyz[i] *= kMmPerInch;
  }
  // [14] Tool length offset: G43.1 takes Z only.
  if (p.axisCommand == AxisCommand::kToolLength && n.toolLengthDynamic && p.axisWords != 4u)
    return Status::kGcodeG43DynamicAxisError;
  // [15] Coordinate system.
  for (int i = 0; i < 3; ++i) p.blockCoord[i] = state.coordSystem[i];
  if ((p.groups & kGroupG12) && n.coordSelect != state.coordSelect)
    for (int i = 0; i < 3; ++i) p.blockCoord[i] = p.coords.wcs[n.coordSelect][i];
  return Status::kOk;
}

// [19] G10 L2/L20: which system, and its new offsets.
Status CheckCoordData(LineParse& p) {
  GcodeBlock& b = p.b;
  const ModalState& state = p.state;
  if (!p.axisWords) return Status::kGcodeNoAxisWords;
  if (!(p.words & (Bit(kP) | Bit(kL)))) return Status::kGcodeValueWordMissing;
  if (!(p.v[kP] <= kCoordSystems)) return Status::kGcodeUnsupportedCoordSys;
  int select = static_cast<int>(std::trunc(p.v[kP]));
  const double l = std::trunc(p.v[kL]);
  if (l != 20) {
    if (l != 2 || (p.words & Bit(kR))) return Status::kGcodeUnsupportedCommand;
  }
  p.words &= ~(Bit(kL) | Bit(kP));
  b.coordIndex = select > 0 ? select - 1 : b.next.coordSelect;
  for (int i = 0; i < 3; ++i) {
    b.coordValues[i] = p.coords.wcs[b.coordIndex][i];
    if (!(p.axisWords & (1u << i))) continue;
    if (l == 20) {
      b.coordValues[i] = state.position[i] - state.g92[i] - p.xyz[i];
      if (i == 2) b.coordValues[i] -= state.toolLengthOffset;
    } else {
      b.coordValues[i] = p.xyz[i];
    }
  }
  return Status::kOk;
}

// [19] Axis words to machine coordinates (G53, G90/G91), then G28/G30's
// stored home and the G53 motion check.
Status CheckTargetAndHome(LineParse& p) {
  GcodeBlock& b = p.b;
  const ModalState& state = p.state;
  if (p.axisCommand != AxisCommand::kToolLength && p.axisWords) {
    for (int i = 0; i < 3; ++i) {
      if (!(p.axisWords & (1u << i))) {
        p.xyz[i] = state.position[i];
      } else if (b.nonModal != NonModal::kAbsolute) {
        if (!b.next.incremental) {
          p.xyz[i] += p.blockCoord[i] + state.g92[i];
          if (i == 2) p.xyz[i] += state.toolLengthOffset;
        } else {
          p.xyz[i] += state.position[i];
        }
      }
    }
  }
  if (b.nonModal == NonModal::kGoHome0 || b.nonModal == NonModal::kGoHome1) {
    const double* home = b.nonModal == NonModal::kGoHome0 ? p.coords.g28 : p.coords.g30;
    for (int i = 0; i < 3; ++i) b.coordValues[i] = home[i];
    if (p.axisWords) {
      for (int i = 0; i < 3; ++i)
        if (!(p.axisWords & (1u << i))) b.coordValues[i] = state.position[i];
      b.intermediate = true;
      for (int i = 0; i < 3; ++i) b.intermediateTarget[i] = p.xyz[i];
    } else {
      p.axisCommand = AxisCommand::kNone;
    }
  } else if (b.nonModal == NonModal::kAbsolute) {
    if (b.next.motion != MotionMode::kSeek && b.next.motion != MotionMode::kLinear)
      return Status::kGcodeG53InvalidMotionMode;
  }
  return Status::kOk;
}

// [19] Non-modal actions.
Status CheckNonModal(LineParse& p) {
  const ModalState& state = p.state;
  switch (p.b.nonModal) {
    case NonModal::kSetCoordData:
      return CheckCoordData(p);
    case NonModal::kSetOffset:
      if (!p.axisWords) return Status::kGcodeNoAxisWords;
      for (int i = 0; i < 3; ++i) {
        if (p.axisWords & (1u << i)) {
          p.xyz[i] = state.position[i] - p.blockCoord[i] - p.xyz[i];
          if (i == 2) p.xyz[i] -= state.toolLengthOffset;
        } else {
          p.xyz[i] = state.g92[i];
        }
      }
      return Status::kOk;
    default:
      return CheckTargetAndHome(p);
  }
}

bool TargetIsStart(const LineParse& p) {
  const double* at = p.state.position;
  return p.xyz[0] == at[0] && p.xyz[1] == at[1] && p.xyz[2] == at[2];
}

// [20] G2/G3: the centre from R or from I J K, and the radius.
Status CheckArc(LineParse& p) {
  GcodeBlock& b = p.b;
  const ModalState& n = b.next;
  const int axis0 = p.axis0, axis1 = p.axis1;
  b.clockwise = n.motion == MotionMode::kCw;
  if (!p.axisWords) return Status::kGcodeNoAxisWords;
  if (!(p.axisWords & ((1u << axis0) | (1u << axis1)))) return Status::kGcodeNoAxisWordsInPlane;
  double x = p.xyz[axis0] - p.state.position[axis0];
  double y = p.xyz[axis1] - p.state.position[axis1];
  if (p.words & Bit(kR)) {
    p.words &= ~Bit(kR);
    if (TargetIsStart(p)) return Status::kGcodeInvalidTarget;
    // End over the start in the plane (a pure helix): no centre follows
    // from R. GRBL divides by zero here and plans NaNs.
    if (x == 0 && y == 0) return Status::kGcodeInvalidTarget;
    double r = p.v[kR] * (n.inches ? kMmPerInch : 1.0);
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
    return Status::kOk;
  }
  if (!(p.ijkWords & ((1u << axis0) | (1u << axis1)))) return Status::kGcodeNoOffsetsInPlane;
  p.words &= ~(Bit(kI) | Bit(kJ) | Bit(kK));
  for (int i = 0; i < 3; ++i)
    b.arcOffset[i] = (p.ijkWords & (1u << i)) ? p.ijk[i] * (n.inches ? kMmPerInch : 1.0) : 0;
  x -= b.arcOffset[axis0];
  y -= b.arcOffset[axis1];
  double targetR = std::hypot(x, y);
  b.arcRadius = std::hypot(b.arcOffset[axis0], b.arcOffset[axis1]);
  double deltaR = std::fabs(targetR - b.arcRadius);
  if (deltaR > 0.005 && (deltaR > 0.5 || deltaR > 0.001 * b.arcRadius))
    return Status::kGcodeInvalidTarget;
  return Status::kOk;
}

// [20] Motion modes.
Status CheckMotion(LineParse& p) {
  const ModalState& n = p.b.next;
  if (n.motion == MotionMode::kNone)
    return p.axisWords ? Status::kGcodeAxisWordsExist : Status::kOk;
  if (p.axisCommand != AxisCommand::kMotion) return Status::kOk;
  if (n.motion == MotionMode::kSeek) {
    if (!p.axisWords) p.axisCommand = AxisCommand::kNone;
    return Status::kOk;
  }
  if (n.feedMmMin == 0.0) return Status::kGcodeUndefinedFeedRate;
  switch (n.motion) {
    case MotionMode::kLinear:
      if (!p.axisWords) p.axisCommand = AxisCommand::kNone;
      return Status::kOk;
    case MotionMode::kCw:
    case MotionMode::kCcw:
      return CheckArc(p);
    default:  // G38.x
      if (!p.axisWords) return Status::kGcodeNoAxisWords;
      return TargetIsStart(p) ? Status::kGcodeInvalidTarget : Status::kOk;
  }
}

// [0] Unused words, and what a jog may not hold.
Status CheckUnused(LineParse& p) {
  const GcodeBlock& b = p.b;
  p.hasTool = p.words & Bit(kT);
  p.words &= b.jog ? ~(Bit(kN) | Bit(kF)) : ~(Bit(kN) | Bit(kF) | Bit(kS) | Bit(kT));
  if (p.axisCommand != AxisCommand::kNone) p.words &= ~(Bit(kX) | Bit(kY) | Bit(kZ));
  if (p.words) return Status::kGcodeUnusedWords;
  if (b.jog) {
    if (p.groups & ~(kGroupG3 | kGroupG6 | kGroupG0)) return Status::kInvalidJogCommand;
    if (b.nonModal != NonModal::kAbsolute && b.nonModal != NonModal::kNone)
      return Status::kInvalidJogCommand;
  }
  return Status::kOk;
}

// Step 3: error-check the whole block, in gc_execute_line's order.
Status CheckBlock(LineParse& p) {
  if (Status s = CheckModes(p); s != Status::kOk) return s;
  if (Status s = CheckNonModal(p); s != Status::kOk) return s;
  if (Status s = CheckMotion(p); s != Status::kOk) return s;
  return CheckUnused(p);
}

// A jog changes no modes; only the parser's position follows it.
void ResolveJog(LineParse& p) {
  GcodeBlock& b = p.b;
  ModalState kept = p.state;
  for (int i = 0; i < 3; ++i) kept.position[i] = b.next.position[i];
  b.next = kept;
  b.jogFeedMmMin = p.feed;
  b.penChange = false;
}

// GRBL 1.1 program end: G1 G17 G90 G94 G54 M5 M9; offsets, units, F and S stay.
void ResolveProgramEnd(LineParse& p) {
  ModalState& n = p.b.next;
  n.motion = MotionMode::kLinear;
  n.plane = 0;
  n.incremental = false;
  n.inverseTime = false;
  n.coordSelect = 0;
  for (int i = 0; i < 3; ++i) n.coordSystem[i] = p.coords.wcs[0][i];
  if (n.spindleOn) p.b.penChange = true;
  n.spindleOn = n.spindleCcw = false;
  n.flood = false;
}

// Step 4: the new modal state and what to execute, in GRBL's order.
void Resolve(LineParse& p) {
  GcodeBlock& b = p.b;
  ModalState& n = b.next;
  const ModalState& state = p.state;
  if (p.hasTool) n.tool = static_cast<uint8_t>(p.v[kT]);
  if (p.groups & kGroupG12)
    for (int i = 0; i < 3; ++i) n.coordSystem[i] = p.blockCoord[i];
  b.penChange = p.spindleWord ? (n.spindleOn != state.spindleOn ||
                                 (n.spindleOn && n.spindleS != state.spindleS))
                              : (state.spindleOn && n.spindleS != state.spindleS);
  if (p.axisCommand == AxisCommand::kToolLength)
    n.toolLengthOffset = n.toolLengthDynamic ? p.xyz[2] : 0;
  if (b.nonModal == NonModal::kSetOffset)
    for (int i = 0; i < 3; ++i) n.g92[i] = p.xyz[i];
  if (b.nonModal == NonModal::kResetOffset)
    for (int i = 0; i < 3; ++i) n.g92[i] = 0;
  if (b.nonModal == NonModal::kSetCoordData && b.coordIndex == n.coordSelect)
    for (int i = 0; i < 3; ++i) n.coordSystem[i] = b.coordValues[i];
  if (b.nonModal == NonModal::kGoHome0 || b.nonModal == NonModal::kGoHome1)
    for (int i = 0; i < 3; ++i) n.position[i] = b.coordValues[i];
  if (n.motion != MotionMode::kNone && p.axisCommand == AxisCommand::kMotion) {
    b.move = true;
    for (int i = 0; i < 3; ++i) b.target[i] = n.position[i] = p.xyz[i];
  }
  if (b.jog) ResolveJog(p);
  if (b.flow == ProgramFlow::kCompleted) ResolveProgramEnd(p);
}

}  // namespace

void ApplyCoordData(const GcodeBlock& block, const ModalState& before, CoordData* coords) {
  const NonModal nm = block.nonModal;
  if (nm == NonModal::kSetCoordData) {
    for (int i = 0; i < 3; ++i) coords->wcs[block.coordIndex][i] = block.coordValues[i];
  } else if (nm == NonModal::kSetHome0 || nm == NonModal::kSetHome1) {
    double* home = nm == NonModal::kSetHome0 ? coords->g28 : coords->g30;
    for (int i = 0; i < 3; ++i) home[i] = before.position[i];
  }
}

// Step 1, a fresh block on a copy of the modes, then steps 2 to 4.
Status ParseGcodeLine(const char* line, int length, const ModalState& state,
                      const CoordData& coords, GcodeBlock* out) {
  LineParse p(state, coords);
  int pos = 0;
  if (length >= 3 && line[0] == '$') {
    p.b.jog = true;  // GRBL enforces G1 and G94 for a jog's checks
    p.b.next.motion = MotionMode::kLinear;
    p.b.next.inverseTime = false;
    pos = 3;
  }
  if (Status s = ImportWords(p, line, length, pos); s != Status::kOk) return s;
  if (Status s = CheckBlock(p); s != Status::kOk) return s;
  Resolve(p);
  *out = p.b;
  return Status::kOk;
}

}  // namespace penrelief::fw
