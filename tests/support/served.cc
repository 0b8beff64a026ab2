#include "tests/support/served.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <csignal>

namespace penrelief::test {

void ExecPenrelief(const std::vector<std::string>& args) {
  std::vector<std::string> full = {PENRELIEF_BINARY};
  full.insert(full.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : full) argv.push_back(s.data());
  argv.push_back(nullptr);
  execv(argv[0], argv.data());
  _exit(127);
}

Served::Served(const std::vector<std::string>& args) {
  int out[2];
  if (pipe(out) != 0) return;
  pid_ = fork();
  if (pid_ == 0) {
    dup2(out[1], 1);
    close(out[0]);
    std::vector<std::string> all = {"simulate", "--pty"};
    all.insert(all.end(), args.begin(), args.end());
    ExecPenrelief(all);
  }
  close(out[1]);
  out_ = out[0];
  char c;
  while (read(out_, &c, 1) == 1 && c != '\n') device_.push_back(c);
}

Served::~Served() {
  Stop();
}

void Served::Signal(int signal) {
  if (pid_ > 0) kill(pid_, signal);
}

int Served::Stop() {
  Signal(SIGTERM);
  return Reap();
}

int Served::Wait() {
  return Reap();
}

int Served::Reap() {
  if (pid_ <= 0) return status_;
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
  // Its output stays open until it ends: a late line must not meet a closed pipe.
  close(out_);
  status_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return status_;
}

int OpenRawTty(const std::string& device) {
  const int fd = open(device.c_str(), O_RDWR | O_NOCTTY);
  if (fd < 0) return -1;
  termios tio;
  tcgetattr(fd, &tio);
  cfmakeraw(&tio);
  cfsetspeed(&tio, B115200);
  tcsetattr(fd, TCSANOW, &tio);
  return fd;
}

}  // namespace penrelief::test
