// Streaming against the simulator on virtual time, its faults injected with
// sim::Faults: flow control against the buffer Bf: reports, throughput, a
// device that falls silent mid-plot, Ctrl-C, and what --resume refuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "drivers/gcode_job.h"
#include "drivers/journal.h"
#include "drivers/plot.h"
#include "machine/profile.h"
#include "simulator/machine_config.h"
#include "simulator/simulator.h"
#include "tests/support/jobs.h"
#include "tests/support/sim_plot.h"

namespace penrelief {
namespace {

using testing::Scratch;

using testing::Servo;

// The servo profile's plotter, reporting Bf: ($10=3) unless told otherwise.
sim::SimConfig Config(int rxBufferBytes = 128, int statusMask = 3) {
  sim::SimConfig c = sim::ConfigFromMachine(Servo());
  c.rxBufferBytes = rxBufferBytes;
  c.firmware.statusMask = statusMask;
  return c;
}

drivers::PlotOptions Options(const std::string& journal = "") {
  drivers::PlotOptions opt;
  opt.machine = Servo();
  opt.journalPath = journal;
  opt.journalEveryS = 0;
  if (std::getenv("PENRELIEF_TEST_LOG"))
    opt.log = [](const std::string& line) { std::fprintf(stderr, "driver: %s\n", line.c_str()); };
  return opt;
}

using testing::PlotOn;

// The pen-down length the uninterrupted job draws on a plotter of `config`.
double WholePenDownMm(const drivers::GcodeJob& job, const sim::SimConfig& config) {
  sim::Simulator whole(config);
  EXPECT_EQ(PlotOn(whole, job, Options()).stream.stop, drivers::StopKind::Finished);
  return whole.Report().penDownMm;
}

TEST(Stream, CharacterCountingNeverOverflowsAndDrawsEverything) {
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(1, 30), "job.gcode", Servo());
  sim::Simulator device(Config());
  drivers::PlotResult r = PlotOn(device, job, Options());
  ASSERT_EQ(r.stream.stop, drivers::StopKind::Finished) << r.stream.message;
  const sim::SimReport rep = device.Report();
  EXPECT_EQ(r.jobAcked, static_cast<int64_t>(job.lines.size()));
  EXPECT_EQ(rep.linesReceived, static_cast<int64_t>(job.lines.size()));
  EXPECT_EQ(rep.bytesLost, 0);
  EXPECT_LE(rep.rxHighWater, 128);
  EXPECT_LE(r.stream.maxBytesInFlight, 128);
  EXPECT_GT(r.stream.maxBytesInFlight, 100);  // the buffer is used, not one line at a time
  // The machine moves on whole steps (1/80 mm): each of the 360 strokes' ends
  // is within half a step of the job's.
  EXPECT_NEAR(rep.penDownMm, job.penDownMm, 360 * 0.0125);
}

TEST(Stream, SmallerBufferFromBfIsObeyed) {
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(2, 10), "job.gcode", Servo());
  sim::Simulator device(Config(64));
  drivers::PlotResult r = PlotOn(device, job, Options());
  ASSERT_EQ(r.stream.stop, drivers::StopKind::Finished) << r.stream.message;
  EXPECT_EQ(r.rxBufferBytes, 64);
  EXPECT_EQ(device.Report().bytesLost, 0);
  EXPECT_LE(device.Report().rxHighWater, 64);
  EXPECT_LE(r.stream.maxBytesInFlight, 64);
}

TEST(Stream, ThroughputCharacterCountingAgainstSendAndWait) {
  // 0.12 mm segments at 50 mm/s take 2.4 ms each, a 22-byte line 1.9 ms on
  // the wire: character counting keeps up, a round trip per line does not.
  drivers::GcodeJob job =
      drivers::ParseJob(testing::MakeJob(5, 20, 200, 0.12), "job.gcode", Servo());
  size_t longest = 0;
  for (const drivers::JobLine& l : job.lines) longest = std::max(longest, l.text.size());
  sim::Simulator cc(Config());
  drivers::PlotResult a = PlotOn(cc, job, Options());
  ASSERT_EQ(a.stream.stop, drivers::StopKind::Finished) << a.stream.message;
  drivers::PlotOptions saw = Options();
  saw.stream.sendAndWait = true;
  sim::Simulator sw(Config());
  drivers::PlotResult b = PlotOn(sw, job, saw);
  ASSERT_EQ(b.stream.stop, drivers::StopKind::Finished) << b.stream.message;
  const sim::SimReport ra = cc.Report(), rb = sw.Report();
  std::printf(
      "simulator at 115200 baud: character counting starvation %.3f s of %.1f s (%.2f%%); "
      "send-and-wait %.3f s of %.1f s (%.2f%%)\n",
      ra.starvationSeconds, ra.plotSeconds, 100 * ra.starvationSeconds / ra.plotSeconds,
      rb.starvationSeconds, rb.plotSeconds, 100 * rb.starvationSeconds / rb.plotSeconds);
  EXPECT_LE(ra.starvationSeconds, 0.01 * ra.plotSeconds);
  EXPECT_GT(rb.starvationSeconds, 10 * ra.starvationSeconds);
  EXPECT_GT(rb.plotSeconds, ra.plotSeconds);
  EXPECT_EQ(rb.bytesLost, 0);
  EXPECT_EQ(b.stream.maxBytesInFlight, static_cast<int64_t>(longest + 1));
}

TEST(Stream, DeviceThatFallsSilentTimesOut) {
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(10, 10), "job.gcode", Servo());
  sim::SimConfig config = Config();
  sim::Simulator device(config);
  drivers::PlotOptions opt = Options();
  opt.onProgress = [&](const drivers::PlotProgress& p) {
    if (p.linesAcked < 40 || config.faults.silent) return;
    config.faults.silent = true;
    device.SetFaults(config.faults);
  };
  drivers::PlotResult r = PlotOn(device, job, opt);
  ASSERT_EQ(r.stream.stop, drivers::StopKind::Silent);
  EXPECT_NE(r.stream.message.find("device stopped answering (no reply in 5 s)"), std::string::npos)
      << r.stream.message;
  EXPECT_GE(r.jobAcked, 40);
}

TEST(Stream, InterruptHoldsThenResumesOrAborts) {
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(11, 10), "job.gcode", Servo());
  const double whole = WholePenDownMm(job, Config());
  for (bool resume : {true, false}) {
    sim::Simulator device(Config());
    drivers::PlotOptions opt = Options();
    bool pressed = false;
    int64_t acked = 0;
    opt.onProgress = [&](const drivers::PlotProgress& p) { acked = p.linesAcked; };
    opt.interrupted = [&] {
      if (pressed || acked < 30) return false;
      return pressed = true;
    };
    opt.askResume = [&] { return resume; };
    drivers::PlotResult r = PlotOn(device, job, opt);
    if (resume) {
      EXPECT_EQ(r.stream.stop, drivers::StopKind::Finished) << r.stream.message;
      // The hold decelerates along the path and the resume goes on from there.
      EXPECT_NEAR(device.Report().penDownMm, whole, 1e-6);
    } else {
      EXPECT_EQ(r.stream.stop, drivers::StopKind::Aborted) << r.stream.message;
      EXPECT_NE(r.stream.message.find("aborted by the user"), std::string::npos);
      EXPECT_LT(device.Report().penDownMm, whole);
      // The abort resets a stopped hold: GRBL's mc_reset raises no ALARM:3 then.
      EXPECT_EQ(device.Report().alarms, 0);
    }
  }
}

TEST(Resume, RefusesABoardThatLostItsPosition) {
  // A board that reboots when the port opens starts at the origin wherever
  // the pen is; without homing, resuming would draw the rest offset.
  machine::MachineProfile m = Servo();
  Scratch dir;
  std::string jobText = testing::MakeJob(21, 25);
  std::string jobPath = dir.Write("job.gcode", jobText);
  drivers::GcodeJob job = drivers::ParseJob(jobText, jobPath, m);
  std::string journal = drivers::JournalPathFor(jobPath);
  sim::SimConfig config = Config();
  config.faults.dropAfterLines = static_cast<int64_t>(job.lines.size()) / 2;
  sim::Simulator device(config);
  drivers::PlotOptions opt = Options(journal);
  opt.journalEveryS = 1;  // it is written at the stop anyway
  ASSERT_EQ(PlotOn(device, job, opt).stream.stop, drivers::StopKind::LinkLost);
  config.faults.dropAfterLines = -1;
  config.faults.powerCycleOnReconnect = true;
  device.SetFaults(config.faults);
  device.Reconnect();
  const double inked = device.Report().penDownMm;
  opt.resume = true;
  try {
    PlotOn(device, job, opt);
    FAIL() << "resumed on a board that lost its position";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lost its position"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("G92"), std::string::npos) << e.what();
  }
  EXPECT_EQ(device.Report().penDownMm, inked);  // nothing drawn offset
}

TEST(Resume, RefusesAChangedJobOrAMissingJournal) {
  Scratch dir;
  machine::MachineProfile m = Servo();
  std::string jobPath = dir.Write("job.gcode", testing::MakeJob(30, 3));
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(30, 3), jobPath, m);
  sim::Simulator device(Config());
  drivers::PlotOptions opt = Options(drivers::JournalPathFor(jobPath));
  opt.resume = true;
  try {
    PlotOn(device, job, opt);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no journal"), std::string::npos) << e.what();
  }
  drivers::WriteJournal(drivers::JournalPathFor(jobPath),
                        {job.hash + 1, static_cast<int64_t>(job.lines.size()), 3, 2, 3});
  try {
    PlotOn(device, job, opt);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("changed since its journal"), std::string::npos);
  }
}

}  // namespace
}  // namespace penrelief
