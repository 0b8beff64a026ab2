// Streaming against the fake GRBL (Bf: reported) on virtual time: flow control, throughput,
// error, alarm and silence stops, and seeded link drops with --resume.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "drivers/gcode_job.h"
#include "drivers/journal.h"
#include "drivers/plot.h"
#include "machine/profile.h"
#include "tests/drivers/drivers_test_util.h"
#include "tests/drivers/fake_grbl.h"

namespace penrelief {
namespace {

using testing::FakeGrbl;
using testing::Scratch;
using testing::Seg;

machine::MachineProfile Servo() {
  return machine::LoadMachine(machine::DefaultMachinePath());
}

std::vector<Seg> Segs(const FakeGrbl& d) {
  std::vector<Seg> out;
  for (const testing::Segment& s : d.trace) out.push_back({s.x0, s.y0, s.x1, s.y1});
  return out;
}

drivers::PlotResult Plot(FakeGrbl& device, const drivers::GcodeJob& job, drivers::PlotOptions opt) {
  std::unique_ptr<drivers::Transport> link = testing::OpenFake(device);
  return drivers::PlotJob(*link, job, opt);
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

TEST(Stream, CharacterCountingNeverOverflowsAndDrawsEverything) {
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(1, 30), "job.gcode", Servo());
  FakeGrbl device;
  drivers::PlotResult r = Plot(device, job, Options());
  ASSERT_EQ(r.stream.stop, drivers::StopKind::Finished) << r.stream.message;
  EXPECT_EQ(r.jobAcked, static_cast<int64_t>(job.lines.size()));
  EXPECT_EQ(device.linesReceived, static_cast<int64_t>(job.lines.size()));
  EXPECT_EQ(device.bytesLost, 0);
  EXPECT_LE(device.maxRxUsed, 128);
  EXPECT_LE(r.stream.maxBytesInFlight, 128);
  EXPECT_GT(r.stream.maxBytesInFlight, 100);  // the buffer is used, not one line at a time
  EXPECT_NEAR(testing::Length(Segs(device)), job.penDownMm, 1e-6);
}

TEST(Stream, SmallerBufferFromBfIsObeyed) {
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(2, 10), "job.gcode", Servo());
  FakeGrbl device(115200, 64);
  drivers::PlotResult r = Plot(device, job, Options());
  ASSERT_EQ(r.stream.stop, drivers::StopKind::Finished) << r.stream.message;
  EXPECT_EQ(r.rxBufferBytes, 64);
  EXPECT_EQ(device.bytesLost, 0);
  EXPECT_LE(r.stream.maxBytesInFlight, 64);
}

TEST(Stream, ThroughputCharacterCountingAgainstSendAndWait) {
  // 0.12 mm segments at 50 mm/s take 2.4 ms each, a 22-byte line 1.9 ms on
  // the wire: character counting keeps up, a round trip per line does not.
  drivers::GcodeJob job =
      drivers::ParseJob(testing::MakeJob(5, 20, 200, 0.12), "job.gcode", Servo());
  size_t longest = 0;
  for (const drivers::JobLine& l : job.lines) longest = std::max(longest, l.text.size());
  FakeGrbl cc;
  drivers::PlotResult a = Plot(cc, job, Options());
  ASSERT_EQ(a.stream.stop, drivers::StopKind::Finished) << a.stream.message;
  drivers::PlotOptions saw = Options();
  saw.stream.sendAndWait = true;
  FakeGrbl sw;
  drivers::PlotResult b = Plot(sw, job, saw);
  ASSERT_EQ(b.stream.stop, drivers::StopKind::Finished) << b.stream.message;
  double plotA = a.stream.endTime - a.stream.startTime;
  double plotB = b.stream.endTime - b.stream.startTime;
  std::printf(
      "fake GRBL 115200 baud: character counting starvation %.3f s of %.1f s (%.2f%%); "
      "send-and-wait %.3f s of %.1f s (%.2f%%)\n",
      cc.starvation, plotA, 100 * cc.starvation / plotA, sw.starvation, plotB,
      100 * sw.starvation / plotB);
  EXPECT_LE(cc.starvation, 0.01 * plotA);
  EXPECT_GT(sw.starvation, cc.starvation);
  EXPECT_EQ(sw.bytesLost, 0);
  EXPECT_EQ(b.stream.maxBytesInFlight, static_cast<int64_t>(longest + 1));
}

TEST(Stream, ErrorStopsAtTheRightLine) {
  Scratch dir;
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(7, 10), "job.gcode", Servo());
  FakeGrbl device;
  device.faults.errorOnLine = 37;
  device.faults.errorCode = 33;
  drivers::PlotResult r = Plot(device, job, Options(dir.File("j.journal")));
  ASSERT_EQ(r.stream.stop, drivers::StopKind::DeviceError);
  EXPECT_EQ(r.failedFileLine, job.lines[36].fileLine);
  EXPECT_EQ(r.jobAcked, 36);
  EXPECT_LE(r.jobDone, 36);
  EXPECT_NE(r.stream.message.find("line " + std::to_string(job.lines[36].fileLine) + " '" +
                                  job.lines[36].text +
                                  "': error:33 (the motion command has an "
                                  "invalid target)"),
            std::string::npos)
      << r.stream.message;
  std::optional<drivers::JournalRecord> rec = drivers::ReadJournal(dir.File("j.journal"));
  ASSERT_TRUE(rec);
  EXPECT_EQ(rec->acked, 36);
  // Nothing after the bad line reached the paper.
  double before = 0;
  for (int i = 0; i < 36; ++i) before += job.lines[static_cast<size_t>(i)].penDownMm;
  EXPECT_LE(testing::Length(Segs(device)), before + 1e-6);
}

TEST(Stream, AlarmStops) {
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(8, 10), "job.gcode", Servo());
  FakeGrbl device;
  device.faults.alarmOnLine = 50;
  drivers::PlotResult r = Plot(device, job, Options());
  ASSERT_EQ(r.stream.stop, drivers::StopKind::Alarm);
  EXPECT_EQ(r.stream.code, 1);
  EXPECT_NE(r.stream.message.find("ALARM:1 (hard limit triggered"), std::string::npos)
      << r.stream.message;
  EXPECT_LE(r.jobAcked, 50);
}

TEST(Stream, SilentDeviceHasNoBanner) {
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(9, 2), "job.gcode", Servo());
  FakeGrbl device;
  device.faults.silent = true;
  device.Advance(1);
  std::unique_ptr<drivers::Transport> link = testing::OpenFake(device);
  (void)link->Read(nullptr, 0, 0);
  drivers::PlotOptions opt = Options();
  opt.device = "/dev/fake";
  try {
    drivers::PlotJob(*link, job, opt);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "/dev/fake: no GRBL banner after a soft reset (waited 5 s): is it a GRBL plotter "
              "at this baud rate?");
  }
}

TEST(Stream, DeviceThatFallsSilentTimesOut) {
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(10, 10), "job.gcode", Servo());
  FakeGrbl device;
  drivers::PlotOptions opt = Options();
  int64_t seen = 0;
  opt.onProgress = [&](const drivers::PlotProgress& p) {
    seen = p.linesAcked;
    if (seen >= 40) device.faults.silent = true;
  };
  drivers::PlotResult r = Plot(device, job, opt);
  ASSERT_EQ(r.stream.stop, drivers::StopKind::Silent);
  EXPECT_NE(r.stream.message.find("device stopped answering (no reply in 5 s)"), std::string::npos)
      << r.stream.message;
}

TEST(Stream, InterruptHoldsThenResumesOrAborts) {
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(11, 10), "job.gcode", Servo());
  for (bool resume : {true, false}) {
    FakeGrbl device;
    drivers::PlotOptions opt = Options();
    bool pressed = false;
    int64_t acked = 0;
    opt.onProgress = [&](const drivers::PlotProgress& p) { acked = p.linesAcked; };
    opt.interrupted = [&] {
      if (pressed || acked < 30) return false;
      return pressed = true;
    };
    opt.askResume = [&] { return resume; };
    drivers::PlotResult r = Plot(device, job, opt);
    if (resume) {
      EXPECT_EQ(r.stream.stop, drivers::StopKind::Finished) << r.stream.message;
      EXPECT_NEAR(testing::Length(Segs(device)), job.penDownMm, 1e-6);
    } else {
      EXPECT_EQ(r.stream.stop, drivers::StopKind::Aborted) << r.stream.message;
      EXPECT_NE(r.stream.message.find("aborted by the user"), std::string::npos);
    }
  }
}

// The link dropped at a seeded random line, the device either reset at once
// (mid-move) or left to finish its planner first, then --resume.
TEST(Resume, SeededLinkDropsGiveTheUninterruptedDrawing) {
  machine::MachineProfile m = Servo();
  Scratch dir;
  std::string jobText = testing::MakeJob(21, 25);
  std::string jobPath = dir.Write("job.gcode", jobText);
  drivers::GcodeJob job = drivers::ParseJob(jobText, jobPath, m);
  FakeGrbl whole;
  ASSERT_EQ(Plot(whole, job, Options()).stream.stop, drivers::StopKind::Finished);
  std::vector<int64_t> inkWhole = testing::Ink(Segs(whole));
  std::mt19937 rng(2024);
  int passed = 0, midLine = 0;
  double maxTwice = 0;
  const int kCases = 24;
  for (int c = 0; c < kCases; ++c) {
    std::string journal = drivers::JournalPathFor(jobPath);
    std::remove(journal.c_str());
    FakeGrbl device;
    device.faults.dropAfterLines =
        std::uniform_int_distribution<int64_t>(5, static_cast<int64_t>(job.lines.size()) - 5)(rng);
    drivers::PlotOptions opt = Options(journal);
    drivers::PlotResult first = Plot(device, job, opt);
    ASSERT_EQ(first.stream.stop, drivers::StopKind::LinkLost) << c << " " << first.stream.message;
    if (c % 2 == 1) device.Advance(std::uniform_real_distribution<double>(0.0, 3.0)(rng));
    device.faults.dropAfterLines = -1;
    device.Reconnect();
    opt.resume = true;
    drivers::PlotResult second = Plot(device, job, opt);
    ASSERT_EQ(second.stream.stop, drivers::StopKind::Finished) << c << " " << second.stream.message;
    midLine += second.resume.midLine;
    std::vector<int64_t> ink = testing::Ink(Segs(device));
    int64_t extra = testing::Unmatched(ink, inkWhole), missing = testing::Unmatched(inkWhole, ink);
    // Position alone cannot tell a travel's last 0.1 mm from a stroke's first
    // when they meet: that much may be inked twice at a junction, no more.
    double twice = testing::Length(Segs(device)) - job.penDownMm;
    maxTwice = std::max(maxTwice, twice);
    EXPECT_EQ(extra, 0) << "case " << c;
    EXPECT_EQ(missing, 0) << "case " << c;
    EXPECT_GT(twice, -0.05) << "case " << c << ": pen-down length missing";
    EXPECT_LT(twice, 0.5) << "case " << c << ": a stroke drawn twice";
    if (extra == 0 && missing == 0 && twice > -0.05 && twice < 0.5) ++passed;
  }
  std::printf(
      "resume after seeded link drops: %d of %d cases equal (%d resumed mid-line); "
      "most pen-down length inked twice %.3f mm\n",
      passed, kCases, midLine, maxTwice);
  EXPECT_EQ(passed, kCases);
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
  FakeGrbl device;
  device.faults.dropAfterLines = static_cast<int64_t>(job.lines.size()) / 2;
  drivers::PlotOptions opt = Options(journal);
  ASSERT_EQ(Plot(device, job, opt).stream.stop, drivers::StopKind::LinkLost);
  device.faults.dropAfterLines = -1;
  device.losePositionOnReconnect = true;
  device.Reconnect();
  opt.resume = true;
  try {
    Plot(device, job, opt);
    FAIL() << "resumed on a board that lost its position";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lost its position"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("G92"), std::string::npos) << e.what();
  }
}

TEST(Resume, RefusesAChangedJobOrAMissingJournal) {
  Scratch dir;
  machine::MachineProfile m = Servo();
  std::string jobPath = dir.Write("job.gcode", testing::MakeJob(30, 3));
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(30, 3), jobPath, m);
  FakeGrbl device;
  drivers::PlotOptions opt = Options(drivers::JournalPathFor(jobPath));
  opt.resume = true;
  try {
    Plot(device, job, opt);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no journal"), std::string::npos) << e.what();
  }
  drivers::WriteJournal(drivers::JournalPathFor(jobPath),
                        {job.hash + 1, static_cast<int64_t>(job.lines.size()), 3, 2, 3});
  try {
    Plot(device, job, opt);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("changed since its journal"), std::string::npos);
  }
}

}  // namespace
}  // namespace penrelief
