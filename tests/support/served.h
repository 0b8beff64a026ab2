// The real binary in a child process: exec'd with arguments, or serving a
// virtual plotter (`simulate --pty`) whose device path the tests connect to.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace penrelief::test {

// In a forked child: replaces it with `penrelief ARGS...` (exit 127 on failure).
[[noreturn]] void ExecPenrelief(const std::vector<std::string>& args);

// `penrelief simulate --pty ARGS...` in its own process, its device read from
// its first line of output; SIGTERM ends it (and writes its outputs).
class Served {
 public:
  explicit Served(const std::vector<std::string>& args);
  ~Served();
  Served(const Served&) = delete;
  Served& operator=(const Served&) = delete;
  const std::string& Device() const { return device_; }
  void Signal(int signal);
  // SIGTERM, then its exit status (-1 when killed).
  int Stop();
  // Its exit status once it ends by itself (`--once` after its client).
  int Wait();

 private:
  int Reap();
  pid_t pid_ = -1;
  int out_ = -1;
  int status_ = -1;
  std::string device_;
};

// A plain sender's end of a device: opened raw at 115200 baud; -1 on failure.
int OpenRawTty(const std::string& device);

}  // namespace penrelief::test
