// The served plotter as a device, through real ptys between processes:
// clients one after the other on one machine, GRBL's answers where senders
// look (a reset after a hold, Ov: and A: after M3 and M5), the link's name,
// outputs on request, a soft reset mid-plot that plot stops at and will
// not resume from blindly, and a lost link resumed where the path comes back
// to the point the pen stopped at.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/atomic_file.h"
#include "drivers/gcode_job.h"
#include "drivers/plot.h"
#include "drivers/transport.h"
#include "machine/profile.h"
#include "simulator/machine_config.h"
#include "simulator/pty_server.h"
#include "simulator/simulator.h"
#include "tests/support/jobs.h"
#include "tests/support/served.h"
#include "tests/support/sim_plot.h"

namespace penrelief {
namespace {

using test::Served;
using testing::RunPenrelief;
using testing::Scratch;

// A plain sender on the device: raw bytes in, replies out.
class Sender {
 public:
  explicit Sender(const std::string& device) : fd_(test::OpenRawTty(device)) {}
  ~Sender() {
    if (fd_ >= 0) close(fd_);
  }
  bool Ok() const { return fd_ >= 0; }
  void Send(const std::string& s) { EXPECT_EQ(write(fd_, s.data(), s.size()), (ssize_t)s.size()); }
  // Reads until `until` has come (dropping what came before it, returned too).
  std::string ReadUntil(const std::string& until, double timeoutS = 20) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutS);
    char buf[512];
    for (;;) {
      const size_t at = got_.find(until);
      if (at != std::string::npos) {
        std::string s = got_.substr(0, at + until.size());
        got_.erase(0, at + until.size());
        return s;
      }
      if (std::chrono::steady_clock::now() > end) return "timeout; got: " + got_;
      fd_set r;
      FD_ZERO(&r);
      FD_SET(fd_, &r);
      timeval tv{0, 50000};
      if (select(fd_ + 1, &r, nullptr, nullptr, &tv) > 0) {
        const ssize_t n = read(fd_, buf, sizeof buf);
        if (n <= 0) return "closed; got: " + got_;
        got_.append(buf, static_cast<size_t>(n));
      }
    }
  }
  // A status report, after whatever else is waiting.
  std::string Status() {
    Send("?");
    std::string s = ReadUntil(">\r\n");
    const size_t at = s.rfind('<');
    return at == std::string::npos ? s : s.substr(at);
  }

 private:
  int fd_ = -1;
  std::string got_;
};

TEST(Served, TwoClientsOneAfterTheOtherShareOneMachine) {
  Scratch dir;
  const std::string link = dir.File("plotter"), report = dir.File("r.json");
  Served server({"--speed", "0", "--link", link, "--report", report, "--png", dir.File("p.png")});
  ASSERT_EQ(server.Device().rfind("/dev/pts/", 0), 0u) << server.Device();
  char target[256] = {};
  ASSERT_GT(readlink(link.c_str(), target, sizeof target - 1), 0);
  EXPECT_EQ(std::string(target), server.Device());
  const std::string first = dir.Write("first.gcode", "G21G90\nG0X40Y30\nM3S1000\nG1X60F3000\nM5\n");
  testing::RunResult a = RunPenrelief({"plot", first, "--port", link});
  ASSERT_EQ(a.exitCode, 0) << a.err;
  {
    // The second client finds the machine where the first left it, pen up, Idle.
    Sender s(link);
    ASSERT_TRUE(s.Ok());
    EXPECT_EQ(s.Status().substr(0, 34), "<Idle|MPos:60.000,30.000,0.000|FS:") << "no reset on open";
  }
  const std::string second = dir.Write("second.gcode", "G21G90\nM3S1000\nG1Y50F3000\nM5\n");
  testing::RunResult b = RunPenrelief({"plot", second, "--port", link});
  ASSERT_EQ(b.exitCode, 0) << b.err;
  // SIGUSR1 writes the outputs now; the plotter keeps serving. The lines: the
  // two jobs' 9 and each plot's $G (it finds the plotter on, running).
  server.Signal(SIGUSR1);
  std::string r;
  for (int i = 0; i < 100 && r.find("\"lines_received\": 11,") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    struct stat st {};
    if (stat(report.c_str(), &st) == 0) r = ReadFile(report);
  }
  EXPECT_NE(r.find("\"lines_received\": 11,"), std::string::npos) << r;
  EXPECT_NE(r.find("\"pen_down_mm\": 40.000,"), std::string::npos) << r;  // 20 mm + 20 mm
  EXPECT_NE(r.find("\"clients\": 3,"), std::string::npos) << r;
  EXPECT_EQ(server.Stop(), 0);
  EXPECT_NE(ReadFile(report).find("\"alarms\": 0,"), std::string::npos);
  struct stat st {};
  EXPECT_NE(lstat(link.c_str(), &st), 0) << "the link goes with the plotter";
}

TEST(Served, GrblAnswersThroughThePty) {
  Served server({"--speed", "1"});
  Sender s(server.Device());
  ASSERT_TRUE(s.Ok());
  // A soft reset after a completed feed hold keeps the position: no ALARM:3,
  // the G-code lock stays open (cncjs's Stop: '!', then 0x18 at Hold:0).
  s.Send("G21G90\nG1X50F600\n");
  s.ReadUntil("ok\r\nok\r\n");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  s.Send("!");
  std::string held;
  for (int i = 0; i < 50 && held.rfind("<Hold:0|", 0) != 0; ++i) held = s.Status();
  ASSERT_EQ(held.rfind("<Hold:0|", 0), 0u) << held;
  s.Send("\x18");
  EXPECT_EQ(s.ReadUntil("help]\r\n"), "\r\nGrbl 1.1h ['$' for help]\r\n");
  s.Send("G0X1\n");
  EXPECT_EQ(s.ReadUntil("\r\n"), "ok\r\n") << "no alarm lock after the reset";
  // Ov: and A: on the report right after M3 and after M5.
  s.Status();
  s.Status();
  s.Send("M3S500\n");
  s.ReadUntil("ok\r\n");
  const std::string on = s.Status();
  EXPECT_NE(on.find("|Ov:100,100,100|A:S>"), std::string::npos) << on;
  s.Send("M5\n");
  s.ReadUntil("ok\r\n");
  const std::string off = s.Status();
  EXPECT_NE(off.find("|Ov:100,100,100>"), std::string::npos) << off;
}

// What each fault below starts from: the job plotted uninterrupted, and a
// second plotter served on a pty in this process at --speed 0 (the fault's
// hook set in `serve.onTurn` runs on the serving thread) until Stop.
struct ServedFault {
  explicit ServedFault(const std::string& text, sim::Faults faults = {})
      : m(testing::Servo()),
        job(dir.Write("job.gcode", text)),
        whole(sim::ConfigFromMachine(m)),
        device(WithFaults(sim::ConfigFromMachine(m), faults)) {
    EXPECT_EQ(testing::PlotOn(whole, drivers::ParseJob(text, job, m), m).stream.stop,
              drivers::StopKind::Finished);  // the reference: the job plotted in process
    std::string error;
    EXPECT_TRUE(server.Open(&error)) << error;
    serve.speed = 0;
    serve.stop = &stop;
  }
  static sim::SimConfig WithFaults(sim::SimConfig c, const sim::Faults& faults) {
    c.faults = faults;
    return c;
  }
  void Start() {
    serving = std::thread([this] { server.Serve(device, serve); });
  }
  void Stop() {
    stop = 1;
    serving.join();
  }
  double PenDownExcessMm() const { return device.Report().penDownMm - whole.Report().penDownMm; }

  Scratch dir;
  const machine::MachineProfile m;
  const std::string job;
  sim::Simulator whole, device;
  sim::PtyServer server;
  volatile std::sig_atomic_t stop = 0;
  sim::ServeOptions serve;
  std::thread serving;
};

// A soft reset while the pen moves (ALARM:3): plot stops and says why, a
// plain --resume is refused, and --resume --from-line N finishes the drawing.
// The plotter is served in this process, so the reset can land while it is
// sure to be moving. Returns the pen-down length drawn beyond the
// uninterrupted run's; `differ` counts the pixels inked unlike it.
double PenDownExcessAfterSoftReset(const std::string& text, int64_t& differ) {
  ServedFault f(text);
  bool reset = false;
  f.serve.onTurn = [&] {
    if (reset || f.device.Report().linesReceived < 200 ||
        f.device.Sample().state != std::string("Run"))
      return;
    const uint8_t ctrlX = 0x18;  // on the wire, as a sender's Stop sends it
    f.device.HostWrite(&ctrlX, 1);
    reset = true;
  };
  f.Start();
  const std::string& job = f.job;
  const std::string port = f.server.DevicePath();
  testing::RunResult first = RunPenrelief({"plot", job, "--port", port});
  EXPECT_TRUE(reset);
  EXPECT_EQ(first.exitCode, 1) << first.err;
  EXPECT_NE(first.err.find("device raised ALARM:3 (reset while in motion"), std::string::npos)
      << first.err;
  const size_t at = first.err.find("--resume --from-line ");
  std::string line = "1";
  EXPECT_NE(at, std::string::npos) << first.err;
  if (at != std::string::npos) line = std::to_string(std::atoi(first.err.c_str() + at + 21));
  testing::RunResult blind = RunPenrelief({"plot", job, "--port", port, "--resume"});
  EXPECT_EQ(blind.exitCode, 1) << blind.err;
  EXPECT_NE(blind.err.find("--resume: the plot was stopped by ALARM:3"), std::string::npos)
      << blind.err;
  EXPECT_NE(blind.err.find("--from-line " + line), std::string::npos) << blind.err;
  testing::RunResult rest =
      RunPenrelief({"plot", job, "--port", port, "--resume", "--from-line", line});
  EXPECT_EQ(rest.exitCode, 0) << rest.err;
  f.Stop();
  differ = 0;
  for (size_t i = 0; i < f.whole.Canvas().size(); ++i)
    differ += (f.whole.Canvas()[i] <= 127) != (f.device.Canvas()[i] <= 127);
  const double twice = f.PenDownExcessMm();
  std::printf(
      "soft reset at line %s: pen-down length %+.3f mm against the uninterrupted run, %lld "
      "pixels differ\n",
      line.c_str(), twice, static_cast<long long>(differ));
  return twice;
}

// The simulator's position survived the reset, so the resume found the stop
// on the job's path: the drawing is the uninterrupted one.
TEST(Served, SoftResetMidPlotStopsAndRefusesABlindResume) {
  int64_t differ = 0;
  const double twice = PenDownExcessAfterSoftReset(testing::MakeJob(31, 40), differ);
  EXPECT_GT(twice, -0.05) << "pen-down length skipped";
  EXPECT_LT(twice, 0.5) << "a stroke drawn twice";
  EXPECT_LT(differ, 50) << "pixels inked differently from the uninterrupted run";
}

// A square drawn over and over with the pen down (a stroke inked in several
// passes): the point the reset stops at lies on every pass. The line offered
// is on the pass that was moving, among the moves the planner still held, not
// on the first pass through that point since the last status report.
TEST(Served, SoftResetOnAStrokeDrawnInPassesResumesInThePassThatMoved) {
  std::string text = "G21\nG90\nM5\nG4 P0.15\nG0 X20 Y20\nM3 S1000\nG4 P0.15\n";
  for (int pass = 0; pass < 8; ++pass)
    for (int side = 0; side < 4; ++side)
      for (int k = 1; k <= 25; ++k) {
        const double t = 4.0 * k,
                     x = side == 0   ? 20 + t
                         : side == 1 ? 120
                         : side == 2 ? 120 - t
                                     : 20,
                     y = side == 0   ? 20
                         : side == 1 ? 20 + t
                         : side == 2 ? 120
                                     : 120 - t;
        text += "G1 X" + std::to_string(x) + " Y" + std::to_string(y) + " F3000\n";
      }
  text += "M5\nG4 P0.15\nG0 X0 Y0\n";
  int64_t differ = 0;
  const double twice = PenDownExcessAfterSoftReset(text, differ);
  EXPECT_GT(twice, -0.05) << "pen-down length skipped";
  EXPECT_LT(twice, 0.5) << "a pass drawn again";
}

// A stroke drawn forward and back in passes with the pen down: every point
// of it is the end of a line many times within a few dozen lines. plot is
// SIGKILLed once the device has received `killAfter` lines; the device runs
// out its queue and rests at the end of the last line it got; plot --resume
// goes on from the journal. Returns the pen-down length drawn beyond the
// uninterrupted run's.
double PenDownExcessAfterKill(int killAfter) {
  std::string text = "G21G90\nM5\nG4P0.15\nG0X50Y50\nM3S1000\nG4P0.15\n";
  for (int pass = 0; pass < 12; ++pass)
    for (int k = 1; k <= 10; ++k)
      text += "G1X" + std::to_string(pass % 2 ? 70 - 2 * k : 50 + 2 * k) + "Y50F3000\n";
  text += "M5\nG4P0.15\nG0X0Y0\n";
  ServedFault f(text);
  std::atomic<pid_t> plot{0};
  f.serve.onTurn = [&] {
    if (f.device.Report().linesReceived < killAfter) return;
    if (const pid_t p = plot.exchange(0); p > 0) kill(p, SIGKILL);
  };
  f.Start();
  const std::string& job = f.job;
  const std::string port = f.server.DevicePath();
  std::fflush(stdout);  // the child must not print this process's buffer again
  const pid_t child = fork();
  if (child == 0) {
    const int null = open("/dev/null", O_RDWR);
    dup2(null, 0), dup2(null, 1), dup2(null, 2);
    test::ExecPenrelief({"plot", job, "--port", port});
  }
  plot = child;
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status)) << "plot ended before the kill";
  testing::RunResult rest = RunPenrelief({"plot", job, "--port", port, "--resume"});
  EXPECT_EQ(rest.exitCode, 0) << rest.err;
  // The killed plot's half-written journal, if the kill came mid-write, is gone too.
  for (const auto& e :
       std::filesystem::directory_iterator(std::filesystem::path(job).parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "left " << e.path();
  f.Stop();
  const double excess = f.PenDownExcessMm();
  std::printf(
      "plot killed after %d lines: pen-down length %+.3f mm against the uninterrupted run\n",
      killAfter, excess);
  return excess;
}

// Each of these kills leaves the device resting on a point that earlier
// passes within the journal's write-ahead ended on too.
TEST(Served, SigkillInAStrokeDrawnInPassesResumesWithoutRedrawing) {
  for (int killAfter : {40, 75, 110})
    EXPECT_NEAR(PenDownExcessAfterKill(killAfter), 0.0, 0.05) << "killed after " << killAfter;
}

// The link goes down once the device has received the job's first `dropAfter`
// lines; they run out, the pen resting at the end of the last. The cable is
// plugged back in and `plot --resume` goes on: the pen-down length is the
// uninterrupted run's. Returns the pen-down length drawn beyond it.
double PenDownExcessAfterLinkDrop(const std::string& text, int dropAfter) {
  sim::Faults drop;
  drop.dropAfterLines = dropAfter;
  ServedFault f(text, drop);
  std::atomic<bool> plugIn{false};
  f.serve.onTurn = [&] {
    if (plugIn.exchange(false)) f.device.Reconnect();
  };
  f.Start();
  const std::string& job = f.job;
  const std::string port = f.server.DevicePath();
  testing::RunResult first = RunPenrelief({"plot", job, "--port", port});
  EXPECT_EQ(first.exitCode, 1) << first.err;
  EXPECT_NE(first.err.find("device stopped answering"), std::string::npos) << first.err;
  plugIn = true;
  testing::RunResult rest = RunPenrelief({"plot", job, "--port", port, "--resume", "--verbose"});
  EXPECT_EQ(rest.exitCode, 0) << rest.err;
  f.Stop();
  const double excess = f.PenDownExcessMm();
  std::printf("link lost after %d lines: pen-down length %+.3f mm against the uninterrupted run\n",
              dropAfter, excess);
  if (std::fabs(excess) > 0.01) std::printf("%s", rest.err.c_str());
  return excess;
}

// A closed loop: the pen stops back at its start, which the loop's first
// side also holds; the resume goes on after the loop, not around it again.
TEST(Served, LinkLostAtTheEndOfAClosedLoopResumesAfterIt) {
  const std::string text =
      "G21G90\nG0X20Y20\nM3S1000\nG4P0.15\nG1X60Y20F3000\nG1X60Y60\nG1X20Y60\nG1X20Y20\n"
      "G1X20Y90\nM5\nG4P0.15\nG0X0Y0\n";
  EXPECT_NEAR(PenDownExcessAfterLinkDrop(text, 8), 0.0, 0.01);
}

// A stroke drawn there and back, as hachures are: the way back ends 9 um
// from where the way there began, inside a step's tolerance of it.
TEST(Served, LinkLostAtTheEndOfAStrokeDrawnBackResumesAfterIt) {
  const std::string text =
      "G21G90\nG0X103.502Y128.865\nM3S1000\nG4P0.15\nG1X103.505Y128.869F3000\n"
      "G1X103.761Y128.492\nG1X104.117Y127.955\nG1X140.117Y107.955\nM5\nG4P0.15\n"
      "G0X140.099Y107.943\nM3S1000\nG4P0.15\nG1X103.743Y128.480\nG1X103.509Y128.859\n"
      "G1X103.509Y160.859\nM5\nG4P0.15\nG0X0Y0\n";
  EXPECT_NEAR(PenDownExcessAfterLinkDrop(text, 15), 0.0, 0.01);
}

}  // namespace
}  // namespace penrelief
