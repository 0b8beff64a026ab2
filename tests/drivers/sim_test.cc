// Against the real simulator: fig13 throughput on virtual time, fig13 through
// a pty between two penrelief processes, faults, and seeded link drops with
// --resume compared as ink canvases.
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "core/atomic_file.h"
#include "core/png_io.h"
#include "drivers/gcode_job.h"
#include "drivers/journal.h"
#include "drivers/plot.h"
#include "machine/profile.h"
#include "simulator/machine_config.h"
#include "simulator/simulator.h"
#include "tests/support/jobs.h"
#include "tests/support/served.h"
#include "tests/support/sim_plot.h"

namespace penrelief {
namespace {

using testing::RunPenrelief;
using testing::Scratch;

using testing::Servo;

// The fig13 job, rendered and toolpathed once per test run by the binary.
const std::string& Fig13Job() {
  static Scratch dir;
  static std::string path = [] {
    std::string gcode = dir.File("fig13.gcode");
    testing::RunResult r =
        RunPenrelief({"render", PENRELIEF_SOURCE_DIR "/scenes/fig13.toml", "-o",
                      dir.File("fig13.svg"), "--gcode", gcode, "--stats", dir.File("stats.json")});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return gcode;
  }();
  return path;
}

struct SimRun {
  drivers::PlotResult plot;
  sim::SimReport report;
  std::vector<uint8_t> canvas;
  int width = 0, height = 0;
};

SimRun PlotOnSim(const drivers::GcodeJob& job, const machine::MachineProfile& m, bool sendAndWait) {
  sim::Simulator device(sim::ConfigFromMachine(m));
  std::unique_ptr<drivers::Transport> link = drivers::OpenSimulator(device);
  drivers::PlotOptions opt;
  opt.machine = m;
  opt.stream.sendAndWait = sendAndWait;
  SimRun run;
  run.plot = drivers::PlotJob(*link, job, opt);
  run.report = device.Report();
  run.canvas = device.Canvas();
  run.width = device.CanvasWidthPx(), run.height = device.CanvasHeightPx();
  return run;
}

// Inked pixels of `a` with no inked pixel of `b` within one pixel, outside
// the `skip` x `skip` pixels at the canvas's top-left corner.
int64_t InkUnmatched(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, int w, int h,
                     int skip = 0) {
  int64_t n = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (x < skip && y < skip) continue;
      if (a[static_cast<size_t>(y) * w + x] > 127) continue;
      bool found = false;
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dx = -1; dx <= 1 && !found; ++dx) {
          int xx = x + dx, yy = y + dy;
          found =
              xx >= 0 && yy >= 0 && xx < w && yy < h && b[static_cast<size_t>(yy) * w + xx] <= 127;
        }
      if (!found) {
        ++n;
      }
    }
  return n;
}

TEST(SimFig13, StreamingKeepsThePlannerFed) {
  machine::MachineProfile m = Servo();
  drivers::GcodeJob job = drivers::LoadJob(Fig13Job(), m);
  SimRun cc = PlotOnSim(job, m, false);
  ASSERT_EQ(cc.plot.stream.stop, drivers::StopKind::Finished) << cc.plot.stream.message;
  EXPECT_EQ(cc.report.linesReceived, static_cast<int64_t>(job.lines.size()));
  EXPECT_EQ(cc.report.okReplies, static_cast<int64_t>(job.lines.size()));
  EXPECT_EQ(cc.report.bytesLost, 0);
  EXPECT_LE(cc.plot.stream.maxBytesInFlight, 128);
  SimRun sw = PlotOnSim(job, m, true);
  ASSERT_EQ(sw.plot.stream.stop, drivers::StopKind::Finished) << sw.plot.stream.message;
  std::printf(
      "fig13 at 115200 baud (%zu lines, plot %.0f s): starvation %.3f s (%.4f%%) with "
      "character counting, %.3f s (%.4f%%) with send-and-wait\n",
      job.lines.size(), cc.report.plotSeconds, cc.report.starvationSeconds,
      100 * cc.report.starvationSeconds / cc.report.plotSeconds, sw.report.starvationSeconds,
      100 * sw.report.starvationSeconds / sw.report.plotSeconds);
  EXPECT_LE(cc.report.starvationSeconds, 0.01 * cc.report.plotSeconds);
  EXPECT_LE(cc.report.starvationSeconds, sw.report.starvationSeconds);
  // The toolpath stage's own estimate of this job is the simulator's plot time within 1%.
  const std::string stats = ReadFile(Fig13Job().substr(0, Fig13Job().rfind('/')) + "/stats.json");
  const size_t final = stats.find("\"final_order\"");
  ASSERT_NE(final, std::string::npos) << stats;
  const size_t at = stats.find("\"plot_time_s\": ", final);
  ASSERT_NE(at, std::string::npos);
  const double estimate = std::atof(stats.c_str() + at + 15);
  std::printf("fig13: toolpath estimate %.1f s, simulator %.1f s\n", estimate,
              cc.report.plotSeconds);
  EXPECT_NEAR(cc.report.plotSeconds, estimate, 0.01 * estimate);
}

// `penrelief plot --port /dev/pts/N` in one process, `penrelief simulate --pty` in another.
TEST(SimFig13, ThroughAPtyTheCanvasEqualsTheInProcessRun) {
  Scratch dir;
  const std::string& job = Fig13Job();
  // Both runs plot all of Figure 13 (minutes of CPU at load 10), so the hang
  // guard is wider than the default.
  const double hangGuardS = 900;
  testing::RunResult local = RunPenrelief(
      {"plot", job, "--sim", "--png", dir.File("local.png"), "--report", dir.File("local.json")},
      hangGuardS);
  ASSERT_EQ(local.exitCode, 0) << local.err;

  test::Served server(
      {"--speed", "0", "--png", dir.File("pty.png"), "--report", dir.File("pty.json")});
  const std::string& device = server.Device();
  ASSERT_EQ(device.rfind("/dev/pts/", 0), 0u) << device;
  testing::RunResult remote =
      RunPenrelief({"plot", job, "--port", device, "--verbose"}, hangGuardS);
  EXPECT_EQ(remote.exitCode, 0) << remote.err;
  EXPECT_NE(remote.err.find("termios fd"), std::string::npos) << remote.err;
  // The served plotter stays on after its client leaves; SIGTERM ends it and
  // writes its outputs.
  EXPECT_EQ(server.Stop(), 0);
  std::string report = ReadFile(dir.File("pty.json"));
  drivers::GcodeJob parsed = drivers::LoadJob(job, Servo());
  // The job's lines and plot's $G (it finds the served plotter on, running).
  std::string lines = std::to_string(parsed.lines.size() + 1);
  EXPECT_NE(report.find("\"lines_received\": " + lines), std::string::npos) << report;
  EXPECT_NE(report.find("\"ok_replies\": " + lines), std::string::npos) << report;
  EXPECT_NE(report.find("\"bytes_lost\": 0,"), std::string::npos) << report;
  // Timing over a pty differs from the virtual wire's (its '?' polls follow
  // the wall clock), but the ink depends on the path alone: pixel for pixel.
  Image a = DecodePng(ReadFile(dir.File("pty.png")), "pty.png");
  Image b = DecodePng(ReadFile(dir.File("local.png")), "local.png");
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.channels, 1);
  ASSERT_EQ(b.channels, 1);
  int64_t extra = InkUnmatched(a.pixels, b.pixels, a.width, a.height);
  int64_t missing = InkUnmatched(b.pixels, a.pixels, a.width, a.height);
  int64_t same = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) same += a.pixels[i] == b.pixels[i];
  std::printf(
      "fig13 through a pty: %lld of %zu pixels identical to the in-process run; %lld "
      "inked pixels with no match within 1 px, %lld missing\n",
      static_cast<long long>(same), a.pixels.size(), static_cast<long long>(extra),
      static_cast<long long>(missing));
  EXPECT_EQ(extra, 0);
  EXPECT_EQ(missing, 0);
  EXPECT_EQ(same, static_cast<int64_t>(a.pixels.size()));
}

TEST(SimLongMove, DaysOfVirtualTimeCostAFewClockStepsAndPolls) {
  // F1 and a 73 m move (4.4e6 s), with the pre-flight forced off: the
  // streamer once polled at 5 Hz of virtual time, 22 million status reports.
  machine::MachineProfile m = Servo();
  drivers::GcodeJob job =
      drivers::ParseJob("G21 G90\nG1 X10 Y0 F1\nG1 X258.147 Y73000\n", "long.gcode", m);
  EXPECT_GT(job.seconds, 4.3e6);
  SimRun run = PlotOnSim(job, m, false);
  ASSERT_EQ(run.plot.stream.stop, drivers::StopKind::Finished) << run.plot.stream.message;
  EXPECT_NEAR(run.report.plotSeconds, job.seconds, 1.0);
  EXPECT_LT(run.report.clockSteps, 2000);
}

TEST(SimFaults, ErrorStopsAtTheRightLine) {
  machine::MachineProfile m = Servo();
  Scratch dir;
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(40, 10), "job.gcode", m);
  sim::SimConfig config = sim::ConfigFromMachine(m);
  config.faults.errorOnLine = 61;
  config.faults.errorCode = 22;
  sim::Simulator device(config);
  std::unique_ptr<drivers::Transport> link = drivers::OpenSimulator(device);
  drivers::PlotOptions opt;
  opt.machine = m;
  opt.journalPath = dir.File("j.journal");
  drivers::PlotResult r = drivers::PlotJob(*link, job, opt);
  ASSERT_EQ(r.stream.stop, drivers::StopKind::DeviceError) << r.stream.message;
  EXPECT_EQ(r.failedFileLine, job.lines[60].fileLine);
  EXPECT_EQ(r.jobAcked, 60);
  EXPECT_LE(r.jobDone, 60);
  std::optional<drivers::JournalRecord> rec = drivers::ReadJournal(dir.File("j.journal"));
  ASSERT_TRUE(rec);
  EXPECT_EQ(rec->acked, 60);
  // Nothing after the refused line reached the paper (the lines already in
  // the device's buffer were held and reset away).
  double before = 0;
  for (int i = 0; i < 60; ++i) before += job.lines[static_cast<size_t>(i)].penDownMm;
  EXPECT_LE(device.Report().penDownMm, before + 0.01);
  EXPECT_GT(device.Report().linesReceived, 61);
  EXPECT_NE(r.stream.message.find("line " + std::to_string(job.lines[60].fileLine) + " '" +
                                  job.lines[60].text +
                                  "': error:22 (feed rate has not yet been set or is undefined)"),
            std::string::npos)
      << r.stream.message;
}

TEST(SimFaults, AlarmStops) {
  machine::MachineProfile m = Servo();
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(41, 10), "job.gcode", m);
  sim::SimConfig config = sim::ConfigFromMachine(m);
  config.faults.alarmOnLine = 45;
  config.faults.alarmCode = 2;
  sim::Simulator device(config);
  drivers::PlotResult r = testing::PlotOn(device, job, m);
  ASSERT_EQ(r.stream.stop, drivers::StopKind::Alarm) << r.stream.message;
  EXPECT_NE(r.stream.message.find("ALARM:2 (g-code motion target exceeds machine travel"),
            std::string::npos)
      << r.stream.message;
  EXPECT_LT(r.jobAcked, 45);
}

TEST(SimFaults, SilentDeviceTimesOut) {
  machine::MachineProfile m = Servo();
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(42, 2), "job.gcode", m);
  sim::SimConfig config = sim::ConfigFromMachine(m);
  config.faults.silent = true;
  sim::Simulator device(config);
  std::unique_ptr<drivers::Transport> link = drivers::OpenSimulator(device);
  drivers::PlotOptions opt;
  opt.machine = m;
  opt.device = "simulator";
  try {
    drivers::PlotJob(*link, job, opt);
    FAIL() << "a silent device plotted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "simulator: no GRBL banner after a soft reset (waited 5 s): is it a GRBL plotter "
              "at this baud rate?");
  }
}

// At least 20 seeded drops of the link, each then --resume'd on the same
// (reconnected) device: the canvas equals the uninterrupted run's within a
// pixel, and the pen-down length equals it (no stroke twice, none skipped).
void SeededDropsThenResume(const machine::MachineProfile& m, const std::string& text, int kCases,
                           int skipCornerPx = 0) {
  Scratch dir;
  std::string jobPath = dir.Write("job.gcode", text);
  drivers::GcodeJob job = drivers::ParseJob(text, jobPath, m);
  SimRun whole = PlotOnSim(job, m, false);
  ASSERT_EQ(whole.plot.stream.stop, drivers::StopKind::Finished);
  std::mt19937 rng(1234);
  int passed = 0, midLine = 0;
  double worstTwice = 0, worstMissing = 0;
  for (int c = 0; c < kCases; ++c) {
    std::remove(drivers::JournalPathFor(jobPath).c_str());
    sim::SimConfig config = sim::ConfigFromMachine(m);
    config.faults.dropAfterLines =
        std::uniform_int_distribution<int64_t>(8, static_cast<int64_t>(job.lines.size()) - 3)(rng);
    sim::Simulator device(config);
    std::unique_ptr<drivers::Transport> link = drivers::OpenSimulator(device);
    drivers::PlotOptions opt;
    opt.machine = m;
    opt.journalPath = drivers::JournalPathFor(jobPath);
    drivers::PlotResult first = drivers::PlotJob(*link, job, opt);
    ASSERT_EQ(first.stream.stop, drivers::StopKind::LinkLost)
        << "case " << c << ": " << first.stream.message;
    if (std::getenv("PENRELIEF_TEST_LOG"))
      std::fprintf(stderr, "status %s mpos %.3f %.3f %.3f wco %d done %lld acked %lld sent %lld\n",
                   first.stream.lastStatus.state.c_str(), first.stream.lastStatus.mpos[0],
                   first.stream.lastStatus.mpos[1], first.stream.lastStatus.mpos[2],
                   first.stream.lastStatus.hasWco, (long long)first.jobDone,
                   (long long)first.jobAcked, (long long)first.jobSent);
    // Half the cases plug the cable back in at once (mid-move), half later.
    if (c % 2 == 1) device.Advance(std::uniform_real_distribution<double>(0.05, 4.0)(rng));
    device.Reconnect();
    opt.resume = true;
    if (std::getenv("PENRELIEF_TEST_LOG"))
      opt.log = [](const std::string& l) { std::fprintf(stderr, "driver: %s\n", l.c_str()); };
    drivers::PlotResult second = drivers::PlotJob(*link, job, opt);
    ASSERT_EQ(second.stream.stop, drivers::StopKind::Finished)
        << "case " << c << ": " << second.stream.message;
    midLine += second.resume.midLine;
    int64_t extra =
        InkUnmatched(device.Canvas(), whole.canvas, whole.width, whole.height, skipCornerPx);
    int64_t missing =
        InkUnmatched(whole.canvas, device.Canvas(), whole.width, whole.height, skipCornerPx);
    double twice = device.Report().penDownMm - whole.report.penDownMm;
    worstTwice = std::max(worstTwice, twice);
    worstMissing = std::min(worstMissing, twice);
    EXPECT_EQ(extra, 0) << "case " << c;
    EXPECT_EQ(missing, 0) << "case " << c;
    EXPECT_LT(twice, 0.5) << "case " << c << ": pen-down length drawn twice";
    EXPECT_GT(twice, -0.05) << "case " << c << ": pen-down length skipped";
    if (extra == 0 && missing == 0 && twice < 0.5 && twice > -0.05) ++passed;
  }
  std::printf(
      "simulator resume on %s: %d of %d seeded link drops give the uninterrupted canvas (%d "
      "resumed mid-line); pen-down length %+.3f..%+.3f mm against uninterrupted\n",
      m.name.c_str(), passed, kCases, midLine, worstMissing, worstTwice);
  EXPECT_EQ(passed, kCases);
}

TEST(SimResume, SeededLinkDropsThenResumeServoPen) {
  SeededDropsThenResume(Servo(), testing::MakeJob(77, 30, 25, 1.5), 22);
}

TEST(SimResume, SeededLinkDropsThenResumeZPenWithHoming) {
  machine::MachineProfile m = machine::LoadMachine(PENRELIEF_SOURCE_DIR "/machines/grbl_z_a3.toml");
  // The simulator's homing cycle leaves a dot of ink at the home corner (its Z
  // home is the pen-down height on this profile); each $H adds one there.
  SeededDropsThenResume(m, testing::MakeZJob(78, 20, 25, 1.5), 12, 10);
}

}  // namespace
}  // namespace penrelief
