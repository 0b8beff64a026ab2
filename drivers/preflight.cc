#include "drivers/preflight.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "core/error.h"
#include "core/format.h"
#include "core/safe_text.h"

namespace penrelief {
namespace {

constexpr const char* kHeader = "; penrelief toolpath for ";
constexpr double kSlackMm = 1e-3;  // the G-code's three decimals

// The name as the G-code header writes it (toolpath/gcode.cc CommentSafe).
std::string AsInHeader(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool ok =
        c >= 0x20 && c < 0x7f && c != '?' && c != '!' && c != '~' && c != '(' && c != ')';
    out += ok ? c : '_';
  }
  return out;
}

// The value of `letter`'s first word in a cleaned line (upper case, no blanks).
bool WordValue(const std::string& line, char letter, double* value) {
  for (size_t i = 0; i < line.size(); ++i) {
    if (line[i] != letter) continue;
    char* end = nullptr;
    *value = std::strtod(line.c_str() + i + 1, &end);
    return end != line.c_str() + i + 1;
  }
  return false;
}

}  // namespace

std::string JobProfileName(const std::string& text) {
  if (text.rfind(kHeader, 0) != 0) return {};
  size_t end = text.find_first_of("\r\n");
  if (end == std::string::npos) end = text.size();
  return text.substr(std::string(kHeader).size(), end - std::string(kHeader).size());
}

void Preflight(const GcodeJob& job, const std::string& text, const MachineProfile& m) {
  const std::string profile = m.path + " (" + Quote(m.name) + ")";
  const std::string force = "; refused before sending (--no-preflight forces it)";
  auto fail = [&](int fileLine, const std::string& what) {
    ThrowData(job.path + ":" + std::to_string(fileLine) + ": " + what + force);
  };
  const std::string made = JobProfileName(text);
  if (!made.empty() && made != AsInHeader(m.name))
    fail(1, "the job was made for " + Quote(made) + ", not for the machine " + profile +
                "; give --machine the profile it was made for");

  // The drawable area in machine coordinates.
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  AreaToMachine(m, 0, 0, x0, y0);
  AreaToMachine(m, m.areaWidthMm, m.areaHeightMm, x1, y1);
  const double minX = std::min(x0, x1), maxX = std::max(x0, x1);
  const double minY = std::min(y0, y1), maxY = std::max(y0, y1);
  const std::string area = "the drawable area of " + profile + " (x " + FormatNumber(minX) + ".." +
                           FormatNumber(maxX) + ", y " + FormatNumber(minY) + ".." +
                           FormatNumber(maxY) + " mm)";
  for (const JobLine& l : job.lines) {
    if (l.text.empty() || l.text[0] == '$') continue;
    const JobState& s = l.after;
    if (l.makesBlock) {
      if (!std::isfinite(s.x) || !std::isfinite(s.y))
        fail(l.fileLine, Quote(l.text) + " moves to a position that is not a number");
      if (s.x < minX - kSlackMm || s.x > maxX + kSlackMm || s.y < minY - kSlackMm ||
          s.y > maxY + kSlackMm)
        fail(l.fileLine, Quote(l.text) + " moves to (" + FormatNumber(s.x) + ", " +
                             FormatNumber(s.y) + ") mm, outside " + area);
      if (s.motion != 0 && s.feedMmMin > m.travelFeedMmMin + 1e-9)
        fail(l.fileLine, Quote(l.text) + " runs at F" + FormatNumber(s.feedMmMin) +
                             " mm/min, faster than the " + FormatNumber(m.travelFeedMmMin) +
                             " mm/min (motion.travel_feed_mm_min) of " + profile);
    }
    double sWord = 0;
    if (m.penKind == PenKind::Servo && WordValue(l.text, 'S', &sWord) && sWord != m.servoDownS &&
        sWord != m.servoUpS)
      fail(l.fileLine, Quote(l.text) + " sets the servo to S" + FormatNumber(sWord) + "; " +
                           profile + " uses S" + std::to_string(m.servoDownS) + " (down) and S" +
                           std::to_string(m.servoUpS) + " (up)");
  }
}

}  // namespace penrelief
