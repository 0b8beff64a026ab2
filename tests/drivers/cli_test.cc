// The penrelief binary's plot and ports commands on bad and good input.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <fstream>
#include <sstream>

#include "tests/support/jobs.h"
#include "tests/support/served.h"

namespace penrelief {
namespace {

using testing::RunPenrelief;
using testing::Scratch;

TEST(PlotCli, PortThatDoesNotExist) {
  Scratch dir;
  std::string job = dir.Write("job.gcode", testing::MakeJob(1, 2));
  testing::RunResult r = RunPenrelief({"plot", job, "--port", "/dev/ttyUSB-none-such"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.err,
            "penrelief: error: /dev/ttyUSB-none-such: no such port (No such file or directory)\n");
}

TEST(PlotCli, PortThatIsNotAPlotter) {
  Scratch dir;
  std::string job = dir.Write("job.gcode", testing::MakeJob(1, 2));
  int master = -1, slave = -1;
  char name[128];
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  close(slave);
  testing::RunResult r = RunPenrelief({"plot", job, "--port", name});
  close(master);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.err, "penrelief: error: " + std::string(name) +
                       ": no GRBL banner after a soft reset (waited 5 s): is it a GRBL plotter at "
                       "this baud rate?\n");
}

TEST(PlotCli, JobThatIsNotGcodeIsRefusedBeforeAnyByteIsSent) {
  Scratch dir;
  std::string bin = dir.Write("job.bin", std::string("\x7f"
                                                     "ELF\x02\x01",
                                                     6));
  testing::RunResult r = RunPenrelief({"plot", bin, "--port", "/dev/ttyUSB-none-such"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.err, "penrelief: error: " + bin + ":1: not G-code: binary byte 0x7f\n");
  std::string text = dir.Write("notes.gcode", "G21\nG90\nplease plot this nicely\nG0 X1\n");
  r = RunPenrelief({"plot", text, "--sim"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.err, "penrelief: error: " + text + ":3: not G-code: \"please plot this nicely\"\n");
  r = RunPenrelief({"plot", dir.File("missing.gcode"), "--sim"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("missing.gcode"), std::string::npos) << r.err;
}

TEST(PlotCli, UsageErrors) {
  Scratch dir;
  std::string job = dir.Write("job.gcode", testing::MakeJob(1, 2));
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"plot", job},
           {"plot", job, "--sim", "--port", "/dev/null"},
           {"plot", job, "--port", "/dev/null", "--png", dir.File("x.png")},
           {"plot", job, "--sim", "--resume"},
           {"plot", job, "--sim", "--baud", "9600"},
           {"plot", job, "--port", "/dev/null", "--baud", "fast"},
           {"plot", job, "--sim", "--png", dir.File("no/such/folder/x.png")},
           {"plot", "--sim"},
           {"ports", "extra"}}) {
    testing::RunResult r = RunPenrelief(args);
    EXPECT_EQ(r.exitCode, 2) << args.size() << ": " << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  }
}

TEST(PlotCli, SimulatorWritesInkAndReport) {
  Scratch dir;
  std::string job = dir.Write("job.gcode", testing::MakeJob(2, 5));
  testing::RunResult r = RunPenrelief({"plot", job, "--sim", "--png", dir.File("ink.png"),
                                       "--report", dir.File("r.json"), "--verbose"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("plotted " + job), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("link: in-process simulator on virtual time"), std::string::npos) << r.err;
  std::ifstream png(dir.File("ink.png"), std::ios::binary);
  char sig[4] = {};
  png.read(sig, 4);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  std::ifstream rep(dir.File("r.json"));
  std::stringstream ss;
  ss << rep.rdbuf();
  EXPECT_NE(ss.str().find("\"bytes_lost\": 0"), std::string::npos) << ss.str();
}

TEST(PlotCli, DryRunRecordsTheStream) {
  Scratch dir;
  std::string job =
      dir.Write("job.gcode", "G21 ; mm\nG0 X1 Y2 (travel)\nM3 S1000\nG1 X3 Y4 F3000\nM5\n");
  testing::RunResult r =
      RunPenrelief({"plot", job, "--port", "record:" + dir.File("dry.gcode"), "--verbose"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("record: prefix: dry run into a file"), std::string::npos) << r.err;
  std::ifstream f(dir.File("dry.gcode"));
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), "G21\nG0X1Y2\nM3S1000\nG1X3Y4F3000\nM5\n");
}

// A signal mid-plot through a pty: feed hold, pen up, and an end without a
// question (stdin is not a terminal; SIGTERM never asks), with the journal
// written; the simulator serves the pty in real time. Returns the exit status
// and puts what the plot said in `said`.
int SignalMidPlot(int signal, std::string* said, bool* journalKept) {
  Scratch dir;
  std::string job = dir.Write("job.gcode", testing::MakeJob(5, 40));
  test::Served server({"--once", "--speed", "1"});
  const std::string& device = server.Device();
  EXPECT_EQ(device.rfind("/dev/pts/", 0), 0u) << device;
  const std::string bin = PENRELIEF_BINARY;
  std::string err = dir.File("err.txt");
  pid_t plot = fork();
  if (plot == 0) {
    int in = open("/dev/null", O_RDONLY);
    int e = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    dup2(in, 0), dup2(e, 2), dup2(e, 1);
    setsid();  // no controlling terminal: the question cannot be asked
    execl(bin.c_str(), bin.c_str(), "plot", job.c_str(), "--port", device.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Signal once the plot is under way: its journal appears with the first sync.
  for (int i = 0; i < 600 && access((job + ".journal").c_str(), F_OK) != 0; ++i) usleep(50000);
  usleep(300000);
  kill(plot, signal);
  int status = 0;
  waitpid(plot, &status, 0);
  server.Wait();
  std::ifstream f(err);
  std::stringstream ss;
  ss << f.rdbuf();
  *said = ss.str();
  *journalKept = std::ifstream(job + ".journal").good();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(PlotCli, CtrlCHoldsAndAbortsWhenNotInteractive) {
  std::string said;
  bool journal = false;
  EXPECT_EQ(SignalMidPlot(SIGINT, &said, &journal), 130) << said;
  EXPECT_NE(said.find(": aborted by the user "), std::string::npos) << said;
  EXPECT_NE(said.find("--resume` continues"), std::string::npos) << said;
  EXPECT_TRUE(journal);
}

TEST(PlotCli, SigtermEndsThePlotCleanlyForAResume) {
  // Not a pause and not a kill: the pen is lifted, the journal kept, 128 + 15.
  std::string said;
  bool journal = false;
  EXPECT_EQ(SignalMidPlot(SIGTERM, &said, &journal), 143) << said;
  EXPECT_NE(said.find(": ended by SIGTERM "), std::string::npos) << said;
  EXPECT_NE(said.find("--resume` continues"), std::string::npos) << said;
  EXPECT_TRUE(journal);
}

TEST(PortsCli, ListsOrSaysThereIsNone) {
  testing::RunResult r = RunPenrelief({"ports"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.out.rfind("plotter controllers:\n", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("serial ports:\n"), std::string::npos);
  EXPECT_NE(r.out.find("usb devices:\n"), std::string::npos);
}

}  // namespace
}  // namespace penrelief
