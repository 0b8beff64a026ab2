// A plot job: the G-code file validated whole before a byte is sent, each line
// reduced to what goes on the wire, with the machine state after it (position,
// modal state, pen) so progress, journal and resume can reason about it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/segment.h"
#include "machine/gcode_header.h"
#include "machine/profile.h"

namespace penrelief::drivers {

// Modal state and position after a line, in millimetres (work coordinates).
struct JobState {
  double x = 0, y = 0, z = 0;
  double feedMmMin = 0;
  int motion = 0;         // 0, 1, 2, 3: the modal G0/G1/G2/G3
  bool inches = false;    // G20
  bool relative = false;  // G91
  int wcs = 54;           // G54..G59
  bool penDown = false;
  int64_t penLine = -1;  // index of the last line that moved the pen, -1: none yet
};

struct JobLine {
  std::string text;         // as sent: comments and blanks removed, upper case
  int fileLine = 0;         // 1-based line in the file
  bool makesBlock = false;  // moves the machine: one planner block (arcs: at least one)
  bool isPen = false;       // raises or lowers the pen
  double seconds = 0;  // the firmware estimate's time from the previous line's answer to this one's
  double penDownMm = 0;  // xy length drawn by this line
  bool pause = false;    // M0: the program holds until cycle start
  int part = -1;         // the pen's part of the job it belongs to (GcodeJob::parts), -1: before
  JobState after;
};

// A pen's part of a job with pens: from its pen line (machine::PenLine) to the next.
struct JobPart {
  machine::JobPen pen;
  int fileLine = 0;       // the pen line's
  int64_t firstLine = 0;  // the first job line after it
};

struct GcodeJob {
  std::string path;      // for messages
  std::string plotArgs;  // how `plot` names this job again (FILE, or FILE --pen NAME); "": path
  std::vector<JobLine> lines;
  uint64_t hash = 0;                  // FNV-1a of the file's bytes
  double seconds = 0, penDownMm = 0;  // seconds: fw::EstimateProgram of the whole job
  std::vector<JobPart> parts;         // a job with pens: one per pen, in drawing order
};

// The pen of job line `index`'s part (the first part's before the first pen
// line); nullptr for a job without pens.
const machine::JobPen* PenAt(const GcodeJob& job, int64_t index);

// The text of a job with pens that draws one pen's part alone: its lines
// before the first pen line, that pen's part without its pause, then home
// and the end of the program, each on its own line number (the lines left out
// are blank). A pen the job lacks is a usage Error naming the job's pens.
std::string PenPartText(const std::string& text, const GcodeJob& job, const std::string& pen);

// Runs on the parsed job and its text before the job's time is estimated
// (the pre-flight, drivers/preflight.h); throws to refuse the job.
using JobCheck = std::function<void(const GcodeJob& job, const std::string& text)>;

// Validates and parses G-code text (`name` for messages): any byte that is
// not printable ASCII, a line that is not G-code, or a line longer than GRBL
// takes is a data Error naming the line. Pen state follows `machine`. Then
// `check`, then the times (fw::EstimateProgram: a few steps per block).
GcodeJob ParseJob(const std::string& text, const std::string& name,
                  const machine::MachineProfile& machine, const JobCheck& check = nullptr);
// Reads and parses a job file.
GcodeJob LoadJob(const std::string& path, const machine::MachineProfile& machine,
                 const JobCheck& check = nullptr);

// The state before line `index` (the state after index - 1, or the start).
JobState StateBefore(const GcodeJob& job, int64_t index);

// The lines that lift the pen on this machine (servo M5 / M3 S<up>, or Z up).
std::vector<std::string> PenUpLines(const machine::MachineProfile& machine);
// The profile's pen-down command and its dwell.
std::vector<std::string> PenDownLines(const machine::MachineProfile& machine);

}  // namespace penrelief::drivers
