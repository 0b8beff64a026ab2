#include "drivers/gcode_job.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/safe_text.h"
#include "drivers/grbl_messages.h"
#include "firmware_host/firmware.h"
#include "firmware_host/gcode.h"
#include "firmware_host/settings.h"
#include "machine/estimate.h"

namespace penrelief::drivers {
namespace {

// GRBL 1.1 keeps 80 characters a line, the newline included.
constexpr size_t kMaxLineChars = fw::Firmware::kLineBufferSize - 1;

uint64_t Fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

[[noreturn]] void Bad(const std::string& name, int line, const std::string& why) {
  ThrowData(name + ":" + std::to_string(line) + ": " + why);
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

// "GRBL answers error:N (what it means)" for a line the firmware refuses;
// a line that is not words at all is not G-code.
[[noreturn]] void Refused(const std::string& name, int lineNo, const std::string& raw,
                          fw::Status status) {
  const int code = static_cast<int>(status);
  if (status == fw::Status::kExpectedCommandLetter || status == fw::Status::kBadNumberFormat)
    Bad(name, lineNo, "not G-code: " + Quote(raw));
  Bad(name, lineNo,
      "GRBL answers error:" + std::to_string(code) + " (" + GrblErrorMeaning(code) + ") to " +
          Quote(raw));
}

// The xy length a checked G2/G3 in the XY plane draws, from the centre and
// radius the firmware's parser found (mc_arc's angle); the chord in other planes.
double DrawnXY(const fw::GcodeBlock& b, const double from[3], const double to[3]) {
  const double chord = std::hypot(to[0] - from[0], to[1] - from[1]);
  const fw::MotionMode mode = b.next.motion;
  if ((mode != fw::MotionMode::kCw && mode != fw::MotionMode::kCcw) || b.next.plane != 0)
    return chord;
  const double r0x = -b.arcOffset[0], r0y = -b.arcOffset[1];
  const double r1x = to[0] - from[0] + r0x, r1y = to[1] - from[1] + r0y;
  double angle = std::atan2(r0x * r1y - r0y * r1x, r0x * r1x + r0y * r1y);
  if (b.clockwise && angle >= -5e-7) angle -= 2 * std::numbers::pi;
  if (!b.clockwise && angle <= 5e-7) angle += 2 * std::numbers::pi;
  return std::fabs(angle) * b.arcRadius;
}

// The job as the firmware sees it, line by line: its parser's modal state and
// coordinate data, the pen rule of the firmware the profile boots.
class JobReader {
 public:
  JobReader(const std::string& name, const machine::MachineProfile& m)
      : name_(name), settings_(machine::FirmwareSettings(m)) {}

  // One cleaned line; the state after it goes into `line`.
  void Read(JobLine& line, const std::string& raw, int64_t index) {
    const std::string& text = line.text;
    if (text[0] == '$' && text.rfind("$J=", 0) != 0) {
      SystemLine(text, raw, line.fileLine);
    } else {
      fw::GcodeBlock block;
      const fw::Status status =
          fw::ParseGcodeLine(text.data(), static_cast<int>(text.size()), modal_, coords_, &block);
      if (status != fw::Status::kOk) Refused(name_, line.fileLine, raw, status);
      Execute(line, block);
    }
    if (line.isPen) st_.penLine = index;
    line.after = st_;
  }

 private:
  // $x=value must be a setting GRBL takes; $H leaves the machine at its origin.
  void SystemLine(const std::string& text, const std::string& raw, int lineNo) {
    if (text.size() >= 2 && std::isdigit(static_cast<unsigned char>(text[1]))) {
      int id = 0;
      double value = 0;
      const fw::Status status =
          fw::CheckSettingLine(text.data(), static_cast<int>(text.size()), &id, &value);
      if (status != fw::Status::kOk) Refused(name_, lineNo, raw, status);
    } else if (text == "$H") {
      for (double& p : modal_.position) p = 0;
      Follow(modal_);
    }
  }

  // The checked line's effects, as the executor makes them.
  void Execute(JobLine& line, const fw::GcodeBlock& b) {
    const bool penDownBefore = st_.penDown;
    const double from[3] = {modal_.position[0], modal_.position[1], modal_.position[2]};
    fw::ApplyCoordData(b, modal_, &coords_);
    modal_ = b.next;
    line.isPen = b.penChange && !settings_.zPen;
    line.pause = b.flow == fw::ProgramFlow::kPaused;
    Follow(modal_);
    const double* to = modal_.position;
    const bool arc =
        b.move && (modal_.motion == fw::MotionMode::kCw || modal_.motion == fw::MotionMode::kCcw);
    const bool moved = std::hypot(to[0] - from[0], to[1] - from[1], to[2] - from[2]) > 1e-9;
    line.makesBlock =
        (b.move || b.nonModal == fw::NonModal::kGoHome0 || b.nonModal == fw::NonModal::kGoHome1) &&
        (moved || arc);
    if (settings_.zPen && std::fabs(to[2] - from[2]) > 1e-9) line.isPen = true;
    // The pen moves before the motion (spindle sync); a Z pen inks while it
    // stays down.
    const bool inks = st_.penDown && (penDownBefore || !settings_.zPen);
    if (line.makesBlock && inks) line.penDownMm = DrawnXY(b, from, to);
  }

  // JobState from the firmware's modal state: work coordinates, modes, pen.
  void Follow(const fw::ModalState& n) {
    st_.x = n.position[0] - n.WorkOffset(0);
    st_.y = n.position[1] - n.WorkOffset(1);
    st_.z = n.position[2] - n.WorkOffset(2);
    st_.feedMmMin = n.feedMmMin;
    if (n.motion <= fw::MotionMode::kCcw) st_.motion = static_cast<int>(n.motion);
    st_.inches = n.inches;
    st_.relative = n.incremental;
    st_.wcs = 54 + n.coordSelect;
    if (settings_.zPen) {
      // As fw::PenTracker: down at or below the threshold once it has been above.
      const bool below = n.position[2] <= settings_.zPenDownMm + 1e-9;
      zAbove_ = zAbove_ || !below;
      st_.penDown = below && zAbove_;
    } else {
      st_.penDown = n.spindleOn && n.spindleS > settings_.servoThresholdS;
    }
  }

  const std::string& name_;
  const fw::Settings settings_;
  fw::ModalState modal_;
  fw::CoordData coords_;
  bool zAbove_ = false;
  JobState st_;
};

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
  JobReader reader(name, m);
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
    reader.Read(line, raw, static_cast<int64_t>(job.lines.size()));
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
  // Every line stays on its own line number (the others blank), so --from-line
  // and the journal name the file's lines with or without --pen.
  std::vector<uint8_t> keep(raw.size() + 1, 0);
  for (int f = 1; f < job.parts.front().fileLine; ++f) keep[static_cast<size_t>(f)] = 1;
  const int end =
      k + 1 < job.parts.size() ? job.parts[k + 1].fileLine : static_cast<int>(raw.size()) + 1;
  for (int f = job.parts[k].fileLine + 1; f < end; ++f) keep[static_cast<size_t>(f)] = 1;
  for (const JobLine& l : job.lines)
    if (l.pause && l.part == static_cast<int>(k))
      keep[static_cast<size_t>(l.fileLine)] = 0;  // the change before this pen goes
  // A part before the last ends parked: home and the end of the job follow, as the job's own.
  if (k + 1 < job.parts.size() && job.lines.size() >= 2)
    for (size_t i = job.lines.size() - 2; i < job.lines.size(); ++i)
      keep[static_cast<size_t>(job.lines[i].fileLine)] = 1;
  std::string out;
  for (int f = 1; f <= static_cast<int>(raw.size()); ++f) {
    if (f == job.parts[k].fileLine)
      out += machine::PenLine(job.parts[k].pen.pen, 0, 1);  // the part is a job of one pen
    else
      out +=
          (keep[static_cast<size_t>(f)] ? raw[static_cast<size_t>(f - 1)] : std::string()) + "\n";
  }
  return out;
}

JobState StateBefore(const GcodeJob& job, int64_t index) {
  if (index <= 0 || job.lines.empty()) return JobState{};
  return job.lines[static_cast<size_t>(index - 1)].after;
}

}  // namespace penrelief::drivers
