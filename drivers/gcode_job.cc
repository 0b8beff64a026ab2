#include "drivers/gcode_job.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/safe_text.h"
#include "firmware_host/gcode.h"
#include "machine/estimate.h"
#include "simulator/simulator.h"

namespace penrelief::drivers {
namespace {

// GRBL 1.1 keeps 80 characters a line, the newline included.
constexpr size_t kMaxLineChars = 79;

uint64_t Fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

[[noreturn]] void Bad(const std::string& name, int line, const std::string& why) {
  ThrowData(name + ":" + std::to_string(line) + ": " + why);
}

struct Word {
  char letter;
  double value;
};

// GRBL's ranges for the words it converts to integers, checked before any
// conversion: the device answers error:N past them (or wraps silently).
void CheckRanges(const std::vector<Word>& words, const std::string& raw, const std::string& name,
                 int lineNo) {
  bool dwell = false;
  for (const Word& w : words) dwell = dwell || (w.letter == 'G' && w.value == 4);
  for (const Word& w : words) {
    const char* why = nullptr;
    if ((w.letter == 'G' || w.letter == 'M') && !(w.value <= 255))
      why = "command number past 255 (GRBL: error:20)";
    else if ((w.letter == 'G' || w.letter == 'M') && w.value < 0)
      why = "negative command number (GRBL: error:20)";
    else if (w.letter == 'N' && !(w.value <= 10000000))
      why = "line number past 10000000 (GRBL: error:27)";
    else if (w.letter == 'T' && !(w.value <= 255))
      why = "tool number past 255 (GRBL: error:38)";
    else if (w.letter == 'L' && !(w.value <= 255))
      why = "L past 255 (GRBL: error:20)";
    else if (w.letter == 'P' && dwell && !(w.value <= fw::kMaxDwellSeconds))
      why = "dwell longer than GRBL's 3276.75 s (error:38)";
    if (why) Bad(name, lineNo, std::string("out of range: ") + why + " in " + Quote(raw));
  }
}

// $N=value: GRBL's setting numbers and integer settings are 8-bit.
void CheckSystemLine(const std::string& clean, const std::string& raw, const std::string& name,
                     int lineNo) {
  size_t eq = clean.find('=');
  if (clean.size() < 2 || eq == std::string::npos ||
      !std::isdigit(static_cast<unsigned char>(clean[1])))
    return;
  double id = std::strtod(clean.substr(1, eq - 1).c_str(), nullptr);
  double value = std::strtod(clean.substr(eq + 1).c_str(), nullptr);
  bool floatSetting =
      id == 11 || id == 12 || id == 24 || id == 25 || id == 27 || id == 30 || id == 31 || id >= 100;
  if (!(id <= 255) || (!floatSetting && !(value <= 255)))
    Bad(name, lineNo,
        "out of range: GRBL keeps setting numbers and integer settings in 8 bits "
        "(error:3) in " +
            Quote(raw));
}

// Removes comments and blanks and upper-cases; checks every byte first.
std::string Clean(const std::string& raw, const std::string& name, int lineNo) {
  std::string out;
  bool inParen = false;
  for (unsigned char c : raw) {
    if (c == '\t') c = ' ';
    if (c < 0x20 || c > 0x7e) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", c);
      Bad(name, lineNo, std::string("not G-code: binary byte ") + hex);
    }
    if (inParen) {
      if (c == ')') inParen = false;
      continue;
    }
    if (c == '(') {
      inParen = true;
      continue;
    }
    if (c == ';') break;
    if (c == ' ') continue;
    out.push_back(static_cast<char>(std::toupper(c)));
  }
  if (inParen) Bad(name, lineNo, "not G-code: unclosed comment in " + Quote(raw));
  return out;
}

std::vector<Word> Words(const std::string& text, const std::string& raw, const std::string& name,
                        int lineNo) {
  static const std::string kLetters = "FGIJKLMNPRSTXYZ";
  std::vector<Word> words;
  size_t i = 0;
  while (i < text.size()) {
    char letter = text[i];
    if (kLetters.find(letter) == std::string::npos) Bad(name, lineNo, "not G-code: " + Quote(raw));
    // A decimal number as GRBL reads it: sign, digits, point (no exponent, no hex).
    size_t j = i + 1;
    if (j < text.size() && (text[j] == '-' || text[j] == '+')) ++j;
    size_t digitsFrom = j;
    bool point = false;
    while (j < text.size() &&
           (std::isdigit(static_cast<unsigned char>(text[j])) || (text[j] == '.' && !point))) {
      point = point || text[j] == '.';
      ++j;
    }
    std::string number = text.substr(i + 1, j - i - 1);
    if (j == digitsFrom || number == "." || number == "-." || number == "+.")
      Bad(name, lineNo, "not G-code: " + Quote(raw));
    double v = std::strtod(number.c_str(), nullptr);
    words.push_back({letter, v});
    i = j;
  }
  return words;
}

// Length in the xy plane of a G17 arc from (x0, y0) to (x1, y1), centre by I J
// or by R as GRBL finds it; the chord when the words do not make an arc.
double ArcLengthXY(double x0, double y0, double x1, double y1, const std::vector<Word>& words,
                   double scale, bool clockwise) {
  bool hasI = false, hasJ = false, hasR = false;
  double i = 0, j = 0, r = 0;
  for (const Word& w : words) {
    if (w.letter == 'I') hasI = true, i = w.value * scale;
    if (w.letter == 'J') hasJ = true, j = w.value * scale;
    if (w.letter == 'R') hasR = true, r = w.value * scale;
  }
  const double dx = x1 - x0, dy = y1 - y0, chord = std::hypot(dx, dy);
  if (hasR) {
    double h = 4 * r * r - dx * dx - dy * dy;
    if (h < 0 || chord == 0) return chord;
    double k = -std::sqrt(h) / chord;
    if (!clockwise) k = -k;
    if (r < 0) k = -k;
    i = 0.5 * (dx - dy * k);
    j = 0.5 * (dy + dx * k);
  } else if (!hasI && !hasJ) {
    return chord;
  }
  const double radius = std::hypot(i, j);
  const double r0x = -i, r0y = -j, r1x = dx - i, r1y = dy - j;
  double angle = std::atan2(r0x * r1y - r0y * r1x, r0x * r1x + r0y * r1y);
  if (clockwise && angle >= -5e-7) angle -= 2 * M_PI;
  if (!clockwise && angle <= 5e-7) angle += 2 * M_PI;
  return std::fabs(angle) * radius;
}

// The plot's clock: the firmware's own estimate of the lines as sent (one
// number with toolpath's stats and the simulator), each line's share the time
// from the previous line's answer to its own.
void EstimateTimes(GcodeJob& job, const machine::MachineProfile& m) {
  std::string text;
  for (const JobLine& l : job.lines) text += l.text + "\n";
  std::vector<double> done(job.lines.size(), 0.0);
  fw::EstimateResult r = machine::EstimateJob(text, m, done.data(), done.size());
  if (r.pastHorizon) {
    const JobLine& at =
        job.lines[std::clamp<size_t>(static_cast<size_t>(r.horizonLine), 1, job.lines.size()) - 1];
    ThrowData(job.path + ":" + std::to_string(at.fileLine) +
              ": the job's plot time passes 1e8 s (three years) by this line: a move or arc "
              "that long is not a drawing");
  }
  double prev = 0;
  for (size_t i = 0; i < job.lines.size(); ++i) {
    double at = std::max(prev, done[i]);
    job.lines[i].seconds = at - prev;
    prev = at;
  }
  job.lines.back().seconds += std::max(0.0, r.seconds - prev);
  job.seconds = std::max(r.seconds, prev);
}

}  // namespace

std::vector<std::string> PenUpLines(const machine::MachineProfile& m) {
  std::vector<std::string> out;
  char buf[64];
  if (m.penKind == machine::PenKind::ZAxis) {
    std::snprintf(buf, sizeof buf, "G0Z%.3f", m.zUpMm);
    out.push_back(buf);
  } else {
    if (m.servoUpS == 0) {
      out.push_back("M5");
    } else {
      std::snprintf(buf, sizeof buf, "M3S%d", m.servoUpS);
      out.push_back(buf);
    }
    if (m.penUpDwellMs > 0) {
      std::snprintf(buf, sizeof buf, "G4P%.3f", m.penUpDwellMs / 1000.0);
      out.push_back(buf);
    }
  }
  return out;
}

std::vector<std::string> PenDownLines(const machine::MachineProfile& m) {
  std::vector<std::string> out;
  char buf[64];
  if (m.penKind == machine::PenKind::ZAxis)
    std::snprintf(buf, sizeof buf, "G1Z%.3fF%.0f", m.zDownMm, m.zFeedMmMin);
  else
    std::snprintf(buf, sizeof buf, "M3S%d", m.servoDownS);
  out.push_back(buf);
  if (m.penDownDwellMs > 0) {
    std::snprintf(buf, sizeof buf, "G4P%.3f", m.penDownDwellMs / 1000.0);
    out.push_back(buf);
  }
  return out;
}

GcodeJob ParseJob(const std::string& text, const std::string& name,
                  const machine::MachineProfile& m, const JobCheck& check) {
  GcodeJob job;
  job.path = name;
  job.hash = Fnv1a(text);
  JobState st;
  bool spindleOn = false;
  double spindleS = 0;
  int lineNo = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t nl = text.find('\n', pos);
    std::string raw = text.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    pos = nl == std::string::npos ? text.size() : nl + 1;
    ++lineNo;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    if (std::optional<machine::JobPen> pen = machine::ParsePenLine(raw)) {
      if (pen->index != static_cast<int>(job.parts.size()) ||
          (!job.parts.empty() && pen->count != job.parts.front().pen.count))
        Bad(name, lineNo,
            "pen line out of order: " + Quote(raw) + " after " + std::to_string(job.parts.size()) +
                " pen lines");
      job.parts.push_back({*pen, lineNo, static_cast<int64_t>(job.lines.size())});
    }
    std::string clean = Clean(raw, name, lineNo);
    if (clean.empty() || clean == "%") continue;
    if (clean.size() > kMaxLineChars)
      Bad(name, lineNo,
          "line is " + std::to_string(clean.size()) +
              " characters without comments and blanks; GRBL takes at most " +
              std::to_string(kMaxLineChars));
    JobLine line;
    line.text = clean;
    line.fileLine = lineNo;
    if (clean.rfind("$J=", 0) == 0) {  // a jog: moves, changes no modes
      std::vector<Word> words = Words(clean.substr(3), raw, name, lineNo);
      CheckRanges(words, raw, name, lineNo);
      bool relative = st.relative, inches = st.inches;
      for (const Word& w : words) {
        if (w.letter == 'G' && w.value == 91) relative = true;
        if (w.letter == 'G' && w.value == 90) relative = false;
        if (w.letter == 'G' && w.value == 20) inches = true;
        if (w.letter == 'G' && w.value == 21) inches = false;
      }
      double target[3] = {st.x, st.y, st.z};
      for (const Word& w : words) {
        int axis = w.letter == 'X' ? 0 : w.letter == 'Y' ? 1 : w.letter == 'Z' ? 2 : -1;
        if (axis >= 0)
          target[axis] = (relative ? target[axis] : 0) + w.value * (inches ? 25.4 : 1.0);
      }
      line.makesBlock = true;
      st.x = target[0], st.y = target[1], st.z = target[2];
      line.after = st;
      job.lines.push_back(line);
      continue;
    }
    if (clean[0] == '$') {  // system command: passes through, changes nothing we track
      CheckSystemLine(clean, raw, name, lineNo);
      line.after = st;
      job.lines.push_back(line);
      continue;
    }
    std::vector<Word> words = Words(clean, raw, name, lineNo);
    CheckRanges(words, raw, name, lineNo);
    JobState before = st;
    bool hasAxis = false, dwell = false;
    double target[3] = {st.x, st.y, st.z};
    bool hasS = false;
    double sWord = 0;
    int motionWord = -1;
    for (const Word& w : words) {
      switch (w.letter) {
        case 'G': {
          int g10 = static_cast<int>(std::lround(w.value * 10));
          if (g10 == 0 || g10 == 10 || g10 == 20 || g10 == 30)
            motionWord = g10 / 10;
          else if (g10 == 40)
            dwell = true;
          else if (g10 == 200)
            st.inches = true;
          else if (g10 == 210)
            st.inches = false;
          else if (g10 == 900)
            st.relative = false;
          else if (g10 == 910)
            st.relative = true;
          else if (g10 >= 540 && g10 <= 590 && g10 % 10 == 0)
            st.wcs = g10 / 10;
          break;
        }
        case 'X':
        case 'Y':
        case 'Z':
          hasAxis = true;
          break;
        case 'S':
          hasS = true, sWord = w.value;
          break;
        case 'M': {
          int mm = static_cast<int>(std::lround(w.value));
          if (mm == 0) line.pause = true;
          if (mm == 3 || mm == 4) spindleOn = true;
          if (mm == 5) spindleOn = false;
          if (mm == 3 || mm == 4 || mm == 5) line.isPen = m.penKind == machine::PenKind::Servo;
          break;
        }
        default:
          break;
      }
    }
    // Units of this block apply to its axis words and feed.
    double scale = st.inches ? 25.4 : 1.0;
    for (const Word& w : words) {
      int axis = w.letter == 'X' ? 0 : w.letter == 'Y' ? 1 : w.letter == 'Z' ? 2 : -1;
      if (axis < 0) continue;
      target[axis] = st.relative ? target[axis] + w.value * scale : w.value * scale;
    }
    for (const Word& w : words)
      if (w.letter == 'F') st.feedMmMin = w.value * scale;
    if (motionWord >= 0) st.motion = motionWord;
    if (hasS) spindleS = sWord;
    if (m.penKind == machine::PenKind::Servo) {
      if (hasS && spindleOn) line.isPen = true;
      st.penDown = spindleOn && spindleS > machine::ServoThresholdS(m);
    }
    if (hasAxis && !dwell) {
      double dx = target[0] - st.x, dy = target[1] - st.y, dz = target[2] - st.z;
      double xy = std::hypot(dx, dy);
      double len = std::sqrt(xy * xy + dz * dz);
      line.makesBlock = len > 1e-9 || st.motion >= 2;
      if (m.penKind == machine::PenKind::ZAxis && std::fabs(dz) > 1e-9) line.isPen = true;
      st.x = target[0], st.y = target[1], st.z = target[2];
      if (m.penKind == machine::PenKind::ZAxis) st.penDown = st.z <= 0.5 * (m.zDownMm + m.zUpMm);
      double drawn = xy;
      bool plane17 = true;
      for (const Word& w : words)
        if (w.letter == 'G' && (w.value == 18 || w.value == 19)) plane17 = false;
      if ((st.motion == 2 || st.motion == 3) && plane17)
        drawn = ArcLengthXY(before.x, before.y, st.x, st.y, words, scale, st.motion == 2);
      if (before.penDown && st.penDown && st.motion != 0) line.penDownMm = drawn;
    }
    if (line.isPen) {
      st.penLine = static_cast<int64_t>(job.lines.size());
    }
    line.after = st;
    line.part = static_cast<int>(job.parts.size()) - 1;
    job.penDownMm += line.penDownMm;
    job.lines.push_back(line);
  }
  if (job.lines.empty()) ThrowData(name + ": no G-code lines in the job");
  if (!job.parts.empty() && static_cast<int>(job.parts.size()) != job.parts.front().pen.count)
    Bad(name, job.parts.back().fileLine,
        "the job names " + std::to_string(job.parts.front().pen.count) + " pens but has " +
            std::to_string(job.parts.size()) + " pen lines");
  if (check) check(job, text);
  EstimateTimes(job, m);
  return job;
}

GcodeJob LoadJob(const std::string& path, const machine::MachineProfile& machine,
                 const JobCheck& check) {
  return ParseJob(ReadFile(path), path, machine, check);
}

double SegmentDistance(double px, double py, double ax, double ay, double bx, double by,
                       double* t) {
  const double dx = bx - ax, dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  const double u = len2 > 0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / len2, 0.0, 1.0) : 0.0;
  if (t) *t = u;
  return std::hypot(ax + u * dx - px, ay + u * dy - py);
}

const machine::JobPen* PenAt(const GcodeJob& job, int64_t index) {
  if (job.parts.empty()) return nullptr;
  const int part = index >= 0 && index < static_cast<int64_t>(job.lines.size())
                       ? job.lines[static_cast<size_t>(index)].part
                       : static_cast<int>(job.parts.size()) - 1;
  return &job.parts[static_cast<size_t>(std::max(part, 0))].pen;
}

std::string PenPartText(const std::string& text, const GcodeJob& job, const std::string& pen) {
  std::vector<std::string> raw;
  for (size_t pos = 0; pos < text.size();) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    raw.push_back(text.substr(pos, nl - pos));
    pos = nl + 1;
  }
  std::string names;
  for (const JobPart& p : job.parts) names += (names.empty() ? "'" : ", '") + p.pen.pen.name + "'";
  size_t k = 0;
  while (k < job.parts.size() && job.parts[k].pen.pen.name != pen) ++k;
  if (k == job.parts.size())
    ThrowUsage(job.path + ": --pen " + Quote(pen) + ": " +
               (job.parts.empty() ? std::string("the job has no pens (it changes none)")
                                  : "the job draws with the pens " + names));
  auto line = [&](int fileLine) { return raw[static_cast<size_t>(fileLine - 1)] + "\n"; };
  std::vector<uint8_t> skip(raw.size() + 1, 0);
  for (const JobLine& l : job.lines)
    if (l.pause && l.part == static_cast<int>(k)) skip[static_cast<size_t>(l.fileLine)] = 1;
  std::string out;
  for (int f = 1; f < job.parts.front().fileLine; ++f) out += line(f);
  const int end =
      k + 1 < job.parts.size() ? job.parts[k + 1].fileLine : static_cast<int>(raw.size()) + 1;
  out += machine::PenLine(job.parts[k].pen.pen, 0, 1);  // the part is a job of one pen
  for (int f = job.parts[k].fileLine + 1; f < end; ++f)
    if (!skip[static_cast<size_t>(f)]) out += line(f);  // the change before this pen goes
  // A part before the last ends parked: home and the end of the job follow, as the job's own.
  if (k + 1 < job.parts.size() && job.lines.size() >= 2)
    for (size_t i = job.lines.size() - 2; i < job.lines.size(); ++i)
      out += line(job.lines[i].fileLine);
  return out;
}

JobState StateBefore(const GcodeJob& job, int64_t index) {
  if (index <= 0 || job.lines.empty()) return JobState{};
  return job.lines[static_cast<size_t>(index - 1)].after;
}

}  // namespace penrelief::drivers
