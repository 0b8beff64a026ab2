// A whole plot: connect, unlock, (on --resume) put the machine back where the
// job left off, stream the job, keep the journal, report progress.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "drivers/gcode_job.h"
#include "drivers/grbl_streamer.h"
#include "machine/profile.h"

namespace penrelief::drivers {

struct PlotProgress {
  int64_t linesAcked = 0, linesTotal = 0;  // job lines
  double fraction = 0;                     // share of the job's estimated time
  double penDownMm = 0, penDownTotalMm = 0;
  double elapsedS = 0, etaS = 0, linesPerS = 0;  // transport clock
  int64_t linesDone = 0;                         // job lines known to have finished moving
  bool hasStatus = false;                        // the device's latest '?' report
  GrblStatus status;
};

// A pause the user answers: the job's M0 (a pen change, with the pen now
// due), or the pen a resumed job goes on with.
struct PauseRequest {
  std::string prompt;                    // one line: what to do, then press Enter
  const machine::JobPen* pen = nullptr;  // the pen to insert; nullptr: a plain M0
  int fileLine = 0;                      // the job line of the pause (0: at resume)
};

// "insert pen 'blue' (0.3 mm, #1f5fbf), then press Enter".
std::string PenPrompt(const machine::Pen& pen);

struct PlotOptions {
  machine::MachineProfile machine;
  StreamOptions stream;
  std::string device = "device";  // names the device in messages
  bool resume = false;
  // With resume: start at this line of the file (its number), trusting the
  // machine's position again: after an alarm that lost it, once the pen has
  // been re-zeroed. 0: where the journal says.
  int fromFileLine = 0;
  std::string journalPath;  // empty: no journal
  // Wall seconds between journal writes while no line goes out, and the most
  // the journal on disk lags after a crash of the system (fsync).
  double journalEveryS = 1.0;
  std::function<void(const PlotProgress&)> onProgress;
  std::function<bool()> interrupted;
  std::function<bool()> terminated;  // see StreamHooks
  std::function<bool()> askResume;
  std::function<char()> realtime;  // see StreamHooks
  // Asked at each pause of the job (parked, pen up) and, on --resume of a
  // job with pens, for the pen it goes on with: true goes on, false aborts.
  // Without it the device stays held at an M0.
  std::function<bool(const PauseRequest&)> onPause;
  std::function<void(const std::string&)> log;
};

// Where a resume starts: job line `from`, the pen travelling (up) to x, y first;
// `midLine` when line `from` was cut part-way and continues from x, y. In a
// job with pens the pen and its dwells are those of line `from`'s part, and a
// pen change's pause there is passed (the pen is asked for before resuming).
struct ResumePlan {
  int64_t from = 0;
  double x = 0, y = 0;
  bool midLine = false;
  bool positionMatched = false;  // the device's position located the stop
  std::vector<StreamLine> preamble;
};

struct PlotResult {
  StreamResult stream;
  ResumePlan resume;
  int64_t jobAcked = 0, jobDone = 0, jobSent = 0;  // job lines, as the journal records them
  int failedFileLine = 0;                          // the file line error:N answered, 0: none
  int rxBufferBytes = 0;
  // An alarm that loses the position (ALARM:1, 3, 6-9) stopped a machine
  // without homing: --resume needs --from-line, offered at this file line.
  bool positionLost = false;
  int fromFileLine = 0;
};

// ALARM:N leaves the machine's position unknown (GRBL: re-homing is needed).
bool AlarmLosesPosition(int code);
// The one line that says the position is lost and how to go on: re-zero the
// pen, then --resume --from-line N.
std::string LostPositionAdvice(const GcodeJob& job, const std::string& device, int fromFileLine);

// The resume plan after a stop with job lines [done, sent) possibly executed,
// the first `ran` of them known to run to their end (acknowledged, and no
// reset since; -1: the device was reset, only `done` ran): the device's
// position (from `status`, where it has one) picks the line it stopped in;
// otherwise the plan restarts at `done`.
ResumePlan PlanResume(const GcodeJob& job, const machine::MachineProfile& machine, int64_t done,
                      int64_t ran, int64_t sent, const GrblStatus* status);

// Job lines as the streamer sends them, from `from` on.
std::vector<StreamLine> StreamLines(const GcodeJob& job, int64_t from);

// Runs the plot; a connection or resume problem is an Error, a stop during
// streaming is in the result (stream.stop != Finished) with the journal written.
PlotResult PlotJob(Transport& link, const GcodeJob& job, const PlotOptions& options);

}  // namespace penrelief::drivers
