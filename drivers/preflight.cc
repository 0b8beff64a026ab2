#include "drivers/preflight.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "core/error.h"
#include "core/format.h"
#include "core/safe_text.h"
#include "machine/gcode_header.h"

namespace penrelief::drivers {
namespace {

constexpr double kSlackMm = 1e-3;  // the G-code's three decimals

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

// The drawable area in machine coordinates, and how a message names it.
struct Area {
  double minX, maxX, minY, maxY;
  std::string text;
};

std::string ProfileName(const machine::MachineProfile& m) {
  return m.path + " (" + Quote(m.name) + ")";
}

Area DrawableArea(const machine::MachineProfile& m) {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  machine::AreaToMachine(m, 0, 0, x0, y0);
  machine::AreaToMachine(m, m.areaWidthMm, m.areaHeightMm, x1, y1);
  Area a{std::min(x0, x1), std::max(x0, x1), std::min(y0, y1), std::max(y0, y1), ""};
  a.text = "the drawable area of " + ProfileName(m) + " (x " + FormatNumber(a.minX) + ".." +
           FormatNumber(a.maxX) + ", y " + FormatNumber(a.minY) + ".." + FormatNumber(a.maxY) +
           " mm)";
  return a;
}

// What is wrong with where a moving line ends; empty when it ends inside.
std::string OutsideArea(const JobLine& l, const Area& a) {
  const JobState& s = l.after;
  if (!std::isfinite(s.x) || !std::isfinite(s.y))
    return Quote(l.text) + " moves to a position that is not a number";
  if (s.x < a.minX - kSlackMm || s.x > a.maxX + kSlackMm || s.y < a.minY - kSlackMm ||
      s.y > a.maxY + kSlackMm)
    return Quote(l.text) + " moves to (" + FormatNumber(s.x) + ", " + FormatNumber(s.y) +
           ") mm, outside " + a.text;
  return {};
}

[[noreturn]] void Refuse(const GcodeJob& job, int fileLine, const std::string& what,
                         const std::string& why) {
  ThrowData(job.path + ":" + std::to_string(fileLine) + ": " + what + why);
}

// A job with pens goes to a profile that has them all: it pauses to change
// them, and a profile without [[pens]] knows neither them nor where to park.
template <typename Fail>
void CheckJobPens(const GcodeJob& job, const machine::MachineProfile& m, const Fail& fail) {
  if (job.parts.empty()) return;
  std::string names;
  for (const JobPart& p : job.parts) names += (names.empty() ? "'" : ", '") + p.pen.pen.name + "'";
  const int changes = static_cast<int>(job.parts.size()) - 1;
  if (!m.namedPens)
    fail(job.parts.front().fileLine,
         "the job draws with " + std::to_string(job.parts.size()) + " pen" +
             (job.parts.size() > 1 ? "s" : "") + " (" + names + ") and changes pens " +
             std::to_string(changes) + " time" + (changes == 1 ? "" : "s") + ", but " +
             ProfileName(m) +
             " has one [pen] and no [[pens]]; give --machine the profile with the pens it was "
             "made for");
  for (const JobPart& p : job.parts)
    if (machine::FindPen(m, p.pen.pen.name) < 0)
      fail(p.fileLine, "the job's pen " + Quote(p.pen.pen.name) + " is not one of the pens of " +
                           ProfileName(m) + " (" + machine::PenNames(m) + ")");
}

}  // namespace

void CheckJobExtent(const GcodeJob& job, const machine::MachineProfile& m, const std::string& why) {
  const Area area = DrawableArea(m);
  for (const JobLine& l : job.lines) {
    if (!l.makesBlock) continue;  // jogs ($J=) included
    const std::string outside = OutsideArea(l, area);
    if (!outside.empty()) Refuse(job, l.fileLine, outside, why);
  }
}

void Preflight(const GcodeJob& job, const std::string& text, const machine::MachineProfile& m) {
  const std::string profile = ProfileName(m);
  const std::string force = "; refused before sending (--no-preflight forces it)";
  auto fail = [&](int fileLine, const std::string& what) { Refuse(job, fileLine, what, force); };
  const std::string made = machine::JobProfileName(text);
  if (!made.empty() && !machine::MadeFor(made, m))
    fail(1, "the job was made for " + Quote(made) + ", not for the machine " + profile +
                "; give --machine the profile it was made for");

  CheckJobPens(job, m, fail);

  const Area area = DrawableArea(m);
  for (const JobLine& l : job.lines) {
    if (l.makesBlock) {  // jogs ($J=) included
      const std::string outside = OutsideArea(l, area);
      if (!outside.empty()) fail(l.fileLine, outside);
    }
    if (l.text.empty() || l.text[0] == '$') continue;
    const JobState& s = l.after;
    if (l.makesBlock) {
      if (s.motion != 0 && s.feedMmMin > m.travelFeedMmMin + 1e-9)
        fail(l.fileLine, Quote(l.text) + " runs at F" + FormatNumber(s.feedMmMin) +
                             " mm/min, faster than the " + FormatNumber(m.travelFeedMmMin) +
                             " mm/min (motion.travel_feed_mm_min) of " + profile);
    }
    double sWord = 0;
    if (m.penKind == machine::PenKind::Servo && WordValue(l.text, 'S', &sWord) &&
        sWord != m.servoDownS && sWord != m.servoUpS)
      fail(l.fileLine, Quote(l.text) + " sets the servo to S" + FormatNumber(sWord) + "; " +
                           profile + " uses S" + std::to_string(m.servoDownS) + " (down) and S" +
                           std::to_string(m.servoUpS) + " (up)");
  }
}

JobCheck PreflightFor(const machine::MachineProfile& machine) {
  return [machine](const GcodeJob& job, const std::string& text) { Preflight(job, text, machine); };
}

}  // namespace penrelief::drivers
