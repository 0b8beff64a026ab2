// Pre-flight before the first byte: a job is checked against the machine
// profile (its header's profile, the area, the feeds, the pen commands); an A3
// job on the A4 profile is refused with nothing written to the port.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <functional>

#include "core/atomic_file.h"
#include "core/error.h"
#include "drivers/gcode_job.h"
#include "drivers/preflight.h"
#include "machine/profile.h"
#include "tests/support/jobs.h"

namespace penrelief {
namespace {

machine::MachineProfile A4() {
  return machine::LoadMachine(std::string(PENRELIEF_SOURCE_DIR) + "/machines/grbl_servo_a4.toml");
}

std::string PreflightError(const std::string& text) {
  const machine::MachineProfile m = A4();
  drivers::GcodeJob job = drivers::ParseJob(text, "j.gcode", m);
  try {
    drivers::Preflight(job, text, m);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Data);
    return e.what();
  }
  return "";
}

TEST(Preflight, AcceptsAJobInsideTheArea) {
  EXPECT_EQ(PreflightError("; penrelief toolpath for GRBL servo pen plotter, A4\nG21 G90\nM5\n"
                           "G0 X0 Y0\nM3 S1000\nG1 X210 Y297 F3000\nM5\nM2\n"),
            "");
  EXPECT_EQ(PreflightError(testing::MakeJob(3, 20)), "");
}

TEST(Preflight, NamesTheFirstOffendingLineAndTheProfile) {
  struct Case {
    const char* job;
    const char* want;
  } cases[] = {
      {"G21 G90\nG0 X10 Y10\nG1 X211 Y10 F3000\nG1 X500 Y10\n",
       "j.gcode:3: \"G1X211Y10F3000\" moves to (211, 10) mm, outside the drawable area of "},
      {"G21 G90\nG0 X10 Y-5\n", "j.gcode:2: \"G0X10Y-5\" moves to (10, -5) mm, outside"},
      {"G21 G90\nG91\nG0 X200\nG0 X20\n", "j.gcode:4: \"G0X20\" moves to (220, 0) mm"},
      {"G20 G90\nG0 X9\n", "j.gcode:2: \"G0X9\" moves to (228.6, 0) mm"},
      {"G21 G90\nG1 X10 Y10 F12000\n",
       "j.gcode:2: \"G1X10Y10F12000\" runs at F12000 mm/min, faster than the 9000 mm/min "
       "(motion.travel_feed_mm_min) of "},
      {"G21 G90\nM3 S400\n", "j.gcode:2: \"M3S400\" sets the servo to S400; "},
      {"; penrelief toolpath for GRBL servo pen plotter, A3\nG21 G90\n",
       "j.gcode:1: the job was made for \"GRBL servo pen plotter, A3\", not for the machine "},
  };
  for (const Case& c : cases) {
    std::string msg = PreflightError(c.job);
    EXPECT_NE(msg.find(c.want), std::string::npos) << "got: " << msg << "\nwant: " << c.want;
    EXPECT_NE(msg.find("grbl_servo_a4.toml (\"GRBL servo pen plotter, A4\")"), std::string::npos)
        << msg;
    EXPECT_NE(msg.find("--no-preflight forces it"), std::string::npos) << msg;
  }
}

// An A3 job as `penrelief toolpath` makes it: a drawing that fills the A3 page.
std::string MakeA3Job(const testing::Scratch& dir, bool keepHeader) {
  std::string svg = dir.Write("a3.svg",
                              "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"297mm\" "
                              "height=\"420mm\" viewBox=\"0 0 297 420\">"
                              "<path d=\"M 5 5 L 292 5 L 292 415 L 5 415 Z M 5 5 L 292 415\"/>"
                              "</svg>");
  std::string job = dir.File("a3.gcode");
  testing::RunResult r =
      testing::RunPenrelief({"toolpath", svg, "--machine", "machines/grbl_servo_a3.toml", "-o", job,
                             "--order-passes", "0"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  std::string text = ReadFile(job);
  if (!keepHeader) text = text.substr(text.find('\n') + 1);
  return dir.Write(keepHeader ? "a3.gcode" : "a3_no_header.gcode", text);
}

// Bytes the other end of a pty received.
size_t Drain(int master) {
  fcntl(master, F_SETFL, O_NONBLOCK);
  size_t total = 0;
  char buf[4096];
  for (;;) {
    ssize_t n = read(master, buf, sizeof buf);
    if (n <= 0) break;
    total += static_cast<size_t>(n);
  }
  return total;
}

TEST(Preflight, RunsBeforeTheTimeEstimate) {
  // F1 and a 73 m move: refused on its geometry before 4.4e6 s are estimated.
  const machine::MachineProfile m = A4();
  const std::string text = "G21 G90\nG1 X10 Y0 F1\nG1 X258.147 Y73000\n";
  double secondsSeen = -1;
  const drivers::JobCheck spy = [&](const drivers::GcodeJob& job, const std::string& t) {
    secondsSeen = job.seconds;
    drivers::PreflightFor(m)(job, t);
  };
  try {
    drivers::ParseJob(text, "long.gcode", m, spy);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("long.gcode:3: \"G1X258.147Y73000\" moves to (258.147, "
                                          "73000) mm, outside the drawable area",
                                          0),
              0u)
        << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
  EXPECT_EQ(secondsSeen, 0.0);
  EXPECT_GT(drivers::ParseJob(text, "long.gcode", m).seconds,
            4.3e6);  // forced: estimated, analytically
}

TEST(Preflight, JogsAreCheckedAgainstTheAreaToo) {
  EXPECT_NE(
      PreflightError("G21 G90\n$J=G90X500Y10F1000\n").find("j.gcode:2: \"$J=G90X500Y10F1000\""),
      std::string::npos);
}

TEST(PreflightCli, A3JobOnTheA4ProfileIsRefusedWithNothingSentToThePort) {
  testing::Scratch dir;
  for (bool header : {true, false}) {
    const std::string job = MakeA3Job(dir, header);
    int master = -1, slave = -1;
    char name[128];
    ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
    testing::RunResult r = testing::RunPenrelief(
        {"plot", job, "--port", name, "--machine", "machines/grbl_servo_a4.toml"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(header ? "a3.gcode:1: the job was made for \"GRBL servo pen plotter, A3\""
                                : "outside the drawable area of "),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("grbl_servo_a4.toml"), std::string::npos) << r.err;
    EXPECT_EQ(Drain(master), 0u) << "bytes reached the port";
    close(slave);
    close(master);
  }
}

TEST(PreflightCli, NoPreflightForcesTheSameJobOntoThePort) {
  testing::Scratch dir;
  const std::string job = MakeA3Job(dir, true);
  int master = -1, slave = -1;
  char name[128];
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  // Nothing answers on the pty: the plot gives up waiting for the banner,
  // after its soft reset has gone out.
  testing::RunResult r = testing::RunPenrelief(
      {"plot", job, "--port", name, "--machine", "machines/grbl_servo_a4.toml", "--no-preflight"});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("no GRBL banner"), std::string::npos) << r.err;
  EXPECT_GT(Drain(master), 0u);
  close(slave);
  close(master);
}

TEST(PreflightCli, SimulateRefusesTheA3JobToo) {
  testing::Scratch dir;
  const std::string job = MakeA3Job(dir, false);
  testing::RunResult r = testing::RunPenrelief({"simulate", job, "--report", dir.File("r.json"),
                                                "--machine", "machines/grbl_servo_a4.toml"});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("outside the drawable area of "), std::string::npos) << r.err;
  EXPECT_FALSE(test::FileExists(dir.File("r.json")));
  r = testing::RunPenrelief({"simulate", job, "--machine", "machines/grbl_servo_a3.toml"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
}

}  // namespace
}  // namespace penrelief
