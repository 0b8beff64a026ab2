// A sender script on the other end of a real pty, as UGS or bCNC would be: it
// homes, jogs with $J= and cancels with 0x85, then runs check mode over a job
// with one line outside the area and gets GRBL 1.1h's answers.
#include <fcntl.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "simulator/pty_server.h"
#include "simulator/simulator.h"
#include "tests/support/served.h"

namespace penrelief::sim {
namespace {

class Sender {
 public:
  explicit Sender(int fd) : fd_(fd) {}
  void Send(const std::string& s) {
    if (write(fd_, s.data(), s.size()) != static_cast<ssize_t>(s.size())) _exit(20);
  }
  // Reads until `until` has arrived (after what was read before); returns it all.
  std::string ReadUntil(const std::string& until) {
    char buf[256];
    for (int i = 0; i < 20000; ++i) {
      size_t at = got_.find(until);
      if (at != std::string::npos) {
        std::string s = got_.substr(0, at + until.size());
        got_.erase(0, at + until.size());
        return s;
      }
      ssize_t n = read(fd_, buf, sizeof buf);
      if (n < 0) _exit(21);
      got_.append(buf, static_cast<size_t>(n));
    }
    _exit(22);
  }

 private:
  int fd_;
  std::string got_;
};

// The sender's side; returns what it saw, in a form the test can compare.
std::string SenderScript(const std::string& device) {
  const int fd = test::OpenRawTty(device);
  if (fd < 0) _exit(10);
  Sender s(fd);
  std::string log;
  log += s.ReadUntil("[MSG:'$H'|'$X' to unlock]\r\n");
  s.Send("$H\n");
  log += s.ReadUntil("ok\r\n");
  s.Send("$J=G91X50F600\n");  // 5 s of jogging at 10 mm/s
  log += s.ReadUntil("ok\r\n");
  usleep(300000);
  s.Send("?");
  std::string jog = s.ReadUntil(">\r\n");
  log += jog.substr(0, 5) + "...\n";  // "<Jog|"
  s.Send("\x85");
  std::string status;
  for (int i = 0; i < 200; ++i) {
    usleep(20000);
    s.Send("?");
    status = s.ReadUntil(">\r\n");
    if (status.rfind("<Idle|", 0) == 0) break;
  }
  double x = -1;
  std::sscanf(status.c_str(), "<Idle|MPos:%lf", &x);
  log +=
      x > 0.5 && x < 49.5 ? "stopped inside the jog\n" : "stopped at " + std::to_string(x) + "\n";
  s.Send("$C\n");
  log += s.ReadUntil("ok\r\n");
  s.Send("G21G90\nG0X10Y10\nG1X20F1000\nG1X5000\nG1X30\n");
  log += s.ReadUntil("[MSG:Reset to continue]\r\n");
  s.Send("\x18");
  log += s.ReadUntil("[MSG:'$H'|'$X' to unlock]\r\n");
  close(fd);
  return log;
}

TEST(PtySender, JogCancelAndCheckModeAnswerAsGrbl) {
  SimConfig c;
  c.firmware.homing = c.firmware.softLimits = true;  // GRBL's soft limits need homing
  Simulator sim(c);
  PtyServer server;
  std::string error;
  ASSERT_TRUE(server.Open(&error)) << error;
  int pipeFd[2];
  ASSERT_EQ(pipe(pipeFd), 0);
  pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(pipeFd[0]);
    std::string log = SenderScript(server.DevicePath());
    if (write(pipeFd[1], log.data(), log.size()) < 0) _exit(30);
    _exit(0);
  }
  close(pipeFd[1]);
  ServeOptions serve;
  serve.speed = 1.0;  // real time, so the cancel lands mid-jog
  serve.once = true;  // the sender's opening resets the board; its closing ends the test
  server.Serve(sim, serve);
  std::string log;
  char buf[4096];
  ssize_t n;
  while ((n = read(pipeFd[0], buf, sizeof buf)) > 0) log.append(buf, static_cast<size_t>(n));
  close(pipeFd[0]);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const std::string banner = "\r\nGrbl 1.1h ['$' for help]\r\n[MSG:'$H'|'$X' to unlock]\r\n";
  // GRBL 1.1h: homing answers ok; the jog is accepted at once; a cancelled jog
  // decelerates and ends Idle where it stopped; in check mode the lines before
  // the one outside the area answer ok, that one raises the critical soft-limit
  // alarm (limits_soft_check from mc_line, also in check mode), and the reset
  // answers its ok before the banner, in the alarm lock.
  EXPECT_EQ(log, banner + "ok\r\n" + "ok\r\n" + "<Jog|...\n" + "stopped inside the jog\n" +
                     "[MSG:Enabled]\r\nok\r\n" + "ok\r\nok\r\nok\r\n" +
                     "ALARM:2\r\n[MSG:Reset to continue]\r\n" + "ok\r\n" + banner);
  EXPECT_EQ(sim.Report().alarms, 1);
}

}  // namespace
}  // namespace penrelief::sim
