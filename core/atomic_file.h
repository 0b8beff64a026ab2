// Output files appear whole or not at all: bytes go to a temporary file in the
// destination folder, which is then renamed over the destination.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

namespace penrelief {

// Throws a usage Error naming `path` when its folder is missing or not writable,
// so a run can refuse a bad output path before doing any work.
void CheckOutputPath(const std::string& path, std::string_view what);

// What a file written by WriteFileAtomic survives whole (the old one or the new).
enum class Durability {
  PowerLoss,     // fsync before the rename: a crash of the system too
  ProcessCrash,  // no fsync: the page cache keeps it when this process dies (SIGKILL)
};

// A file that appears whole or not at all: its bytes go to a temporary file
// in the destination's folder (path.tmp.PID.XXXXXX), renamed over it by
// Commit; destroyed uncommitted, it leaves nothing. Errors are data Errors
// naming the path; after one the file is gone. Creating the first in a
// process for a path removes the temporary files of writers to it that have
// died. With PowerLoss, once a file written in pieces passes a megabyte, a
// thread syncs what is appended as it comes, so Commit's fsync waits for the
// last of it only.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path, Durability durability = Durability::PowerLoss);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  void Append(std::string_view bytes);
  // fsync unless ProcessCrash, then rename over the destination.
  void Commit();

 private:
  static constexpr size_t kSyncBytes = size_t{1} << 20;  // syncing behind starts past this
  void SyncBehind();
  void StopSyncing();
  [[noreturn]] void Fail(const std::string& what, int err);

  std::string path_, temporary_;
  Durability durability_;
  int fd_ = -1;
  std::thread syncer_;
  std::mutex syncMutex_;  // guards the four below
  std::condition_variable syncWake_;
  size_t written_ = 0, synced_ = 0;
  bool syncStop_ = false;
  int syncError_ = 0;
};

// Writes `bytes` to `path` as one AtomicFile.
void WriteFileAtomic(const std::string& path, std::string_view bytes,
                     Durability durability = Durability::PowerLoss);

// Reads a whole file; throws a data Error naming the path when it cannot.
std::string ReadFile(const std::string& path);

}  // namespace penrelief
