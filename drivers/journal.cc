#include "drivers/journal.h"

#include <sys/stat.h>

#include <cinttypes>
#include <cstdio>

#include "core/atomic_file.h"
#include "core/error.h"

namespace penrelief::drivers {

std::string JournalPathFor(const std::string& jobPath) {
  return jobPath + ".journal";
}

void WriteJournal(const std::string& path, const JournalRecord& r, Durability durability) {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "penrelief-journal 1\njob %016" PRIx64 " %" PRId64 "\nacked %" PRId64
                "\ndone %" PRId64 "\nsent %" PRId64 "\n",
                r.jobHash, r.jobLines, r.acked, r.done, r.sent);
  std::string text = buf;
  if (r.alarm != 0)
    text += "alarm " + std::to_string(r.alarm) + " " + std::to_string(r.alarmLine) + "\n";
  if (r.written > 0) text += "written " + std::to_string(r.written) + "\n";
  if (r.flushed) text += "flushed\n";
  WriteFileAtomic(path, text, durability);
}

std::optional<JournalRecord> ReadJournal(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return std::nullopt;
  std::string text = ReadFile(path);
  JournalRecord r;
  int version = 0;
  int n = std::sscanf(text.c_str(),
                      "penrelief-journal %d job %" SCNx64 " %" SCNd64 " acked %" SCNd64
                      " done %" SCNd64 " sent %" SCNd64,
                      &version, &r.jobHash, &r.jobLines, &r.acked, &r.done, &r.sent);
  if (n != 6 || r.sent < r.acked || r.sent > r.jobLines || version != 1 || r.acked < 0 ||
      r.done < 0 || r.done > r.acked || r.acked > r.jobLines)
    ThrowData(path + ": damaged job journal");
  r.flushed = text.find("\nflushed\n") != std::string::npos;
  // An optional line: the alarm that stopped the plot.
  const size_t at = text.find("\nalarm ");
  if (at != std::string::npos &&
      (std::sscanf(text.c_str() + at + 7, "%d %d", &r.alarm, &r.alarmLine) != 2 || r.alarm < 1 ||
       r.alarm > 255 || r.alarmLine < 1))
    ThrowData(path + ": damaged job journal");
  // An optional line: the lines written before the record.
  const size_t written = text.find("\nwritten ");
  if (written != std::string::npos &&
      (std::sscanf(text.c_str() + written + 9, "%" SCNd64, &r.written) != 1 || r.written < 1 ||
       r.written > r.sent))
    ThrowData(path + ": damaged job journal");
  return r;
}

}  // namespace penrelief::drivers
