#include "core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>
#include <vector>

#include "core/error.h"

namespace penrelief {
namespace {

// The umask, read once (reading it means setting it, which is process-wide).
mode_t ProcessUmask() {
  static const mode_t mask = [] {
    mode_t m = umask(0);
    umask(m);
    return m;
  }();
  return mask;
}

std::string FolderOf(const std::string& path) {
  std::filesystem::path p(path);
  std::string folder = p.parent_path().string();
  return folder.empty() ? "." : folder;
}

// Whether process `pid` no longer exists (not merely someone else's).
bool ProcessGone(long pid) {
  return pid > 0 && kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

// Removes `path`'s temporary files (path.tmp.PID.XXXXXX) left by writers that
// died mid-write (SIGKILL, power loss), once per path and process.
void RemoveStaleTemporaries(const std::string& path) {
  static std::mutex mutex;
  static std::set<std::string> swept;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (!swept.insert(path).second) return;
  }
  const std::string prefix = std::filesystem::path(path).filename().string() + ".tmp.";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(FolderOf(path), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const size_t dot = rest.find('.');
    if (dot == 0 || dot == std::string::npos || rest.find_first_not_of("0123456789") != dot ||
        dot > 9)
      continue;
    if (ProcessGone(std::stol(rest.substr(0, dot)))) std::filesystem::remove(entry.path(), ec);
  }
}

}  // namespace

void CheckOutputPath(const std::string& path, std::string_view what) {
  if (path.empty()) ThrowUsage(std::string(what) + ": empty output path");
  std::string folder = FolderOf(path);
  struct stat st {};
  if (stat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    ThrowUsage(path + ": cannot write " + std::string(what) + ": folder '" + folder +
               "' does not exist");
  if (access(folder.c_str(), W_OK) != 0)
    ThrowUsage(path + ": cannot write " + std::string(what) + ": folder '" + folder +
               "' is not writable");
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    ThrowUsage(path + ": cannot write " + std::string(what) + ": it is a folder");
}

AtomicFile::AtomicFile(const std::string& path, Durability durability)
    : path_(path), durability_(durability) {
  RemoveStaleTemporaries(path);
  // The writer's pid in the name, so a later writer can tell a dead one's leftovers.
  std::string tmpl = path + ".tmp." + std::to_string(getpid()) + ".XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  fd_ = mkstemp(name.data());
  if (fd_ < 0) ThrowData(path + ": cannot create temporary file: " + std::strerror(errno));
  temporary_ = name.data();
}

AtomicFile::~AtomicFile() {
  StopSyncing();
  if (fd_ >= 0) close(fd_);
  if (!temporary_.empty()) unlink(temporary_.c_str());
}

void AtomicFile::Fail(const std::string& what, int err) {
  StopSyncing();
  close(fd_);
  fd_ = -1;
  unlink(temporary_.c_str());
  temporary_.clear();
  ThrowData(path_ + ": " + what + ": " + std::strerror(err));
}

void AtomicFile::Append(std::string_view bytes) {
  if (fd_ < 0) ThrowData(path_ + ": written after it was committed or failed");
  const char* p = bytes.data();
  size_t left = bytes.size();
  while (left > 0) {
    ssize_t n = write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      Fail("write failed", errno);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  size_t before;
  {
    std::lock_guard<std::mutex> lock(syncMutex_);
    before = written_;
    written_ += bytes.size();
  }
  // More after the first megabyte: a file written in pieces as they are made
  // (one written whole has nothing to sync beside).
  if (durability_ == Durability::PowerLoss && before >= kSyncBytes) SyncBehind();
}

// The disk takes what is written while more is appended: a thread syncs the
// data written so far, again and again, so Commit's fsync has only the last
// to wait for (its time grows with the bytes it flushes: 0.7 ms a MB here).
void AtomicFile::SyncBehind() {
  if (syncer_.joinable()) {
    syncWake_.notify_one();
    return;
  }
  try {
    syncer_ = std::thread([this] {
      std::unique_lock<std::mutex> lock(syncMutex_);
      for (;;) {
        syncWake_.wait(lock, [&] { return syncStop_ || written_ > synced_; });
        if (syncStop_) return;
        const size_t upTo = written_;
        lock.unlock();
        const int err = fdatasync(fd_) == 0 ? 0 : errno;
        lock.lock();
        synced_ = upTo;
        if (err != 0 && syncError_ == 0) syncError_ = err;
      }
    });
  } catch (const std::system_error&) {
    // No thread: Commit's fsync takes it all.
  }
}

void AtomicFile::StopSyncing() {
  if (!syncer_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(syncMutex_);
    syncStop_ = true;
  }
  syncWake_.notify_one();
  syncer_.join();
}

void AtomicFile::Commit() {
  if (fd_ < 0) ThrowData(path_ + ": committed twice or after a failure");
  // Temporary files from mkstemp are 0600; outputs get the usual umask mode.
  fchmod(fd_, 0666 & ~ProcessUmask());
  StopSyncing();
  if (syncError_ != 0) Fail("write failed", syncError_);
  if (durability_ == Durability::PowerLoss && fsync(fd_) != 0) Fail("write failed", errno);
  const int closed = close(fd_);
  fd_ = -1;
  if (closed != 0) {
    const int err = errno;
    unlink(temporary_.c_str());
    temporary_.clear();
    ThrowData(path_ + ": write failed: " + std::strerror(err));
  }
  if (std::rename(temporary_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    unlink(temporary_.c_str());
    temporary_.clear();
    ThrowData(path_ + ": cannot rename temporary file into place: " + std::strerror(err));
  }
  temporary_.clear();
}

void WriteFileAtomic(const std::string& path, std::string_view bytes, Durability durability) {
  AtomicFile file(path, durability);
  file.Append(bytes);
  file.Commit();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowData(path + ": cannot read: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace penrelief
