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

namespace {

void WriteViews(const std::string& path, std::span<const std::string_view> pieces,
                Durability durability) {
  RemoveStaleTemporaries(path);
  // The writer's pid in the name, so a later writer can tell a dead one's leftovers.
  std::string tmpl = path + ".tmp." + std::to_string(getpid()) + ".XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  int fd = mkstemp(name.data());
  if (fd < 0) ThrowData(path + ": cannot create temporary file: " + std::strerror(errno));
  for (std::string_view piece : pieces) {
    const char* p = piece.data();
    size_t left = piece.size();
    while (left > 0) {
      ssize_t n = write(fd, p, left);
      if (n < 0) {
        if (errno == EINTR) continue;
        int err = errno;
        close(fd);
        unlink(name.data());
        ThrowData(path + ": write failed: " + std::strerror(err));
      }
      p += n;
      left -= static_cast<size_t>(n);
    }
  }
  // Temporary files from mkstemp are 0600; outputs get the usual umask mode.
  fchmod(fd, 0666 & ~ProcessUmask());
  int synced = durability == Durability::PowerLoss ? fsync(fd) : 0, syncErr = errno;
  if (close(fd) != 0 && synced == 0) synced = -1, syncErr = errno;
  if (synced != 0) {
    unlink(name.data());
    ThrowData(path + ": write failed: " + std::strerror(syncErr));
  }
  if (std::rename(name.data(), path.c_str()) != 0) {
    int err = errno;
    unlink(name.data());
    ThrowData(path + ": cannot rename temporary file into place: " + std::strerror(err));
  }
}

}  // namespace

void WriteFileAtomic(const std::string& path, std::string_view bytes, Durability durability) {
  WriteViews(path, std::span<const std::string_view>(&bytes, 1), durability);
}

void WriteFileAtomic(const std::string& path, std::span<const std::string> pieces,
                     Durability durability) {
  const std::vector<std::string_view> views(pieces.begin(), pieces.end());
  WriteViews(path, views, durability);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowData(path + ": cannot read: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace penrelief
