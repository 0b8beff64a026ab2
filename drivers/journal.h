// The job journal beside the job (JOB.gcode.journal): how far the device got,
// written atomically (temporary file, then rename) so a crash leaves either
// the old or the new record; fsync'd where it must survive a system crash.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "core/atomic_file.h"

namespace penrelief::drivers {

struct JournalRecord {
  uint64_t jobHash = 0;
  int64_t jobLines = 0;
  int64_t acked = 0;  // job lines the device acknowledged (received into its planner)
  int64_t done = 0;   // job lines known to have finished moving (done <= acked)
  int64_t sent = 0;   // job lines written to the link (acked <= sent): the most that may have run
  int alarm = 0;      // the ALARM:N that stopped the plot, 0: none
  int alarmLine = 0;  // ... and the file line the machine stopped in
  // The plot's stop reset the device (an error, an abort, an alarm): acknowledged
  // lines still queued were dropped, so only `done` lines are known to have run.
  // Without it (a crash, a lost link) every acknowledged line runs to its end.
  bool flushed = false;
  // Job lines written before this record while the plot ran: a device whose
  // sender died got them all, so it ran at least these (0: not known).
  int64_t written = 0;
};

std::string JournalPathFor(const std::string& jobPath);  // JOB.gcode.journal

void WriteJournal(const std::string& path, const JournalRecord& record,
                  Durability durability = Durability::PowerLoss);
// The journal at `path`, or nothing when there is none; a damaged one is a data Error.
std::optional<JournalRecord> ReadJournal(const std::string& path);

}  // namespace penrelief::drivers
