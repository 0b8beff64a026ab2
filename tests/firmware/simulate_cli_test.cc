// End to end: the real penrelief binary's simulate command, in-process and
// on a pty with a plain termios sender.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

TEST(SimulateCommand, JobToInkTraceAndReport) {
  test::ScratchDir dir;
  std::string job = dir.Write("job.gcode",
                              "G21 G90\nG0 X20 Y20\nM3 S1000\nG4 P0.15\nG1 X120 Y20 F3000\n"
                              "G1 X120 Y120\nM5\nG4 P0.15\nG0 X0 Y0\nM2\n");
  test::RunResult r =
      test::RunPenrelief({"simulate", job, "--png", dir.File("ink.png"), "--trace",
                          dir.File("trace.svg"), "--report", dir.File("report.json")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("1 lifts, 10 lines, 0 errors"), std::string::npos) << r.out;
  std::string report = ReadFile(dir.File("report.json"));
  EXPECT_NE(report.find("\"pen_down_mm\": 200.000"), std::string::npos) << report;
  EXPECT_NE(ReadFile(dir.File("trace.svg")).find("<polyline points=\"20.000,277.000"),
            std::string::npos);
  EXPECT_TRUE(test::FileExists(dir.File("ink.png")));
}

TEST(SimulateCommand, BadInputs) {
  test::ScratchDir dir;
  std::string job = dir.Write("bad.gcode", "G1 X10 Q1 F100\n");
  EXPECT_EQ(test::RunPenrelief({"simulate", job}).exitCode, 1);
  EXPECT_EQ(test::RunPenrelief({"simulate"}).exitCode, 2);
  EXPECT_EQ(test::RunPenrelief({"simulate", job, "--speed", "fast"}).exitCode, 2);
  EXPECT_EQ(test::RunPenrelief({"simulate", dir.File("missing.gcode")}).exitCode, 1);
}

TEST(SimulateCommand, PtyServesATermiosSender) {
  int out[2];
  ASSERT_EQ(pipe(out), 0);
  pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    dup2(out[1], 1);
    close(out[0]);
    execl(PENRELIEF_BINARY, PENRELIEF_BINARY, "simulate", "--pty", "--once", "--speed", "0",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out[1]);
  std::string path;
  char c;
  while (read(out[0], &c, 1) == 1 && c != '\n') path += c;
  ASSERT_EQ(path.rfind("/dev/pts/", 0), 0u) << path;
  int fd = open(path.c_str(), O_RDWR | O_NOCTTY);
  ASSERT_GE(fd, 0);
  termios tio;
  tcgetattr(fd, &tio);
  cfmakeraw(&tio);
  tcsetattr(fd, TCSANOW, &tio);
  const char job[] = "G21 G90\nG0 X5\n";
  ASSERT_EQ(write(fd, job, sizeof job - 1), static_cast<ssize_t>(sizeof job - 1));
  std::string got;
  char buf[256];
  while (got.find("ok\r\nok\r\n") == std::string::npos) {
    ssize_t n = read(fd, buf, sizeof buf);
    ASSERT_GT(n, 0);
    got.append(buf, static_cast<size_t>(n));
  }
  EXPECT_NE(got.find("Grbl 1.1h"), std::string::npos);
  close(fd);  // EOF: with --once the server ends
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  close(out[0]);
}

}  // namespace
}  // namespace penrelief
