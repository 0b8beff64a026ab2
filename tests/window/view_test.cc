// The simulator window's GL-free side: the ink pyramid against a from-scratch
// reduction, the viewer's canvas fed from another thread against the
// simulator's own paper, the device follower against the simulator's paper,
// and the window's controls (feed hold and resume, abort) through the
// streamer, all on the simulator's virtual clock.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include "core/atomic_file.h"
#include "core/timer.h"
#include "drivers/gcode_job.h"
#include "drivers/journal.h"
#include "drivers/plot.h"
#include "drivers/preflight.h"
#include "machine/profile.h"
#include "simulator/machine_config.h"
#include "tests/support/jobs.h"
#include "tests/support/sim_plot.h"
#include "viewer/device_follow.h"
#include "viewer/plot_feed.h"
#include "viewer/plot_watch.h"
#include "viewer/view_model.h"

namespace penrelief {
namespace {

using testing::Servo;

// Inked pixels of `a` with none of `b` within one pixel.
int64_t Unmatched(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, int w, int h) {
  int64_t n = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (a[static_cast<size_t>(y) * w + x] > 127) continue;
      bool found = false;
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dx = -1; dx <= 1 && !found; ++dx) {
          const int xx = x + dx, yy = y + dy;
          found =
              xx >= 0 && yy >= 0 && xx < w && yy < h && b[static_cast<size_t>(yy) * w + xx] <= 127;
        }
      n += !found;
    }
  return n;
}

TEST(InkPyramid, LevelsEqualAFreshReductionAfterRandomInk) {
  std::mt19937 rng(7);
  const int w = 301, h = 157;  // odd sizes: the edge pixels take three
  viewer::InkPyramid p(w, h);
  std::uniform_real_distribution<double> ux(0, w / 10.0), uy(0, h / 10.0);
  for (int i = 0; i < 40; ++i) {
    p.Touch(sim::InkSegment(p.Canvas(), w, h, 10, 0.3, ux(rng), uy(rng), ux(rng), uy(rng)));
    if (i % 7 == 0) p.Settle([](int, const sim::PixelRect&) {});
  }
  int calls = 0;
  p.Settle([&](int, const sim::PixelRect&) { ++calls; });
  EXPECT_GT(calls, 0);
  ASSERT_EQ(p.Width(p.Levels() - 1), 1);
  ASSERT_EQ(p.Height(p.Levels() - 1), 1);
  // The reference: each level reduced whole from the one below.
  std::vector<uint8_t> below(p.Pixels(0), p.Pixels(0) + static_cast<size_t>(w) * h);
  for (int level = 1; level < p.Levels(); ++level) {
    const int sw = p.Width(level - 1), sh = p.Height(level - 1), lw = p.Width(level),
              lh = p.Height(level);
    std::vector<uint8_t> ref(static_cast<size_t>(lw) * lh);
    for (int y = 0; y < lh; ++y)
      for (int x = 0; x < lw; ++x) {
        int sum = 0, n = 0;
        const int ys = std::min(2 * y, sh - 1),
                  ye = y == lh - 1 ? sh - 1 : std::min(2 * y + 1, sh - 1);
        const int xs = std::min(2 * x, sw - 1),
                  xe = x == lw - 1 ? sw - 1 : std::min(2 * x + 1, sw - 1);
        for (int yy = ys; yy <= ye; ++yy)
          for (int xx = xs; xx <= xe; ++xx) sum += below[static_cast<size_t>(yy) * sw + xx], ++n;
        ref[static_cast<size_t>(y) * lw + x] = static_cast<uint8_t>((sum + n / 2) / n);
      }
    ASSERT_TRUE(std::equal(ref.begin(), ref.end(), p.Pixels(level))) << "level " << level;
    below = ref;
  }
}

struct Viewed {
  drivers::PlotResult plot;
  sim::SimReport report;
  std::vector<uint8_t> simCanvas, viewCanvas;
  int w = 0, h = 0;
  bool sawHold = false;
};

// Plots `text` on the simulator with a viewer consuming the feed on another
// thread (exact moves, or following the device from its reports).
Viewed PlotWatched(const std::string& text, bool follow,
                   const std::function<void(const drivers::PlotProgress&, viewer::PlotControls&)>&
                       onProgress = {}) {
  const machine::MachineProfile m = Servo();
  const drivers::GcodeJob job = drivers::ParseJob(text, "job.gcode", m);
  const sim::SimConfig config = sim::ConfigFromMachine(m);
  sim::Simulator device(config);
  std::unique_ptr<drivers::Transport> raw = drivers::OpenSimulator(device);
  viewer::PlotFeed feed;
  viewer::PlotControls controls;
  viewer::SimFeeder feeder(config, feed);
  std::unique_ptr<drivers::Transport> paced;
  if (!follow) device.SetObserver(&feeder);
  paced = viewer::PaceTransport(*raw, controls.timeFactor, [&] {
    if (!follow) feeder.Publish(device);
  });
  drivers::PlotOptions opt;
  opt.machine = m;
  Viewed v;
  opt.onProgress = [&](const drivers::PlotProgress& p) {
    if (p.hasStatus && p.status.state.rfind("Hold", 0) == 0) v.sawHold = true;
    if (onProgress) onProgress(p, controls);
  };
  viewer::WatchPlot(opt, feed, controls);
  viewer::ViewModel model(config);
  viewer::DeviceFollower follower(job, m);
  std::atomic<bool> ended{false};
  std::thread viewer([&] {
    for (;;) {
      const bool last = ended.load();
      viewer::FeedBatch b = feed.Take();
      model.Add(std::move(b));
      if (follow) {
        std::vector<viewer::ViewMove> moves;
        follower.Update(model.MutableStatus(), moves);
        model.AddMoves(moves);
      }
      model.Apply(-1);
      if (last) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  v.plot = drivers::PlotJob(*paced, job, opt);
  if (!follow) feeder.Publish(device, true);
  feed.Update([&](viewer::FeedStatus& s) {
    s.ended = true;
    s.finished = v.plot.stream.stop == drivers::StopKind::Finished;
  });
  ended = true;
  viewer.join();
  v.report = device.Report();
  v.simCanvas = device.Canvas();
  v.viewCanvas.assign(model.Ink().Pixels(0),
                      model.Ink().Pixels(0) +
                          static_cast<size_t>(device.CanvasWidthPx()) * device.CanvasHeightPx());
  v.w = device.CanvasWidthPx(), v.h = device.CanvasHeightPx();
  return v;
}

TEST(PlotFeed, TheViewersCanvasIsTheSimulatorsPaperAndThePlotIsUnchanged) {
  const std::string job = testing::MakeJob(11, 40);
  Viewed v = PlotWatched(job, false);
  ASSERT_EQ(v.plot.stream.stop, drivers::StopKind::Finished) << v.plot.stream.message;
  int64_t differ = 0;
  for (size_t i = 0; i < v.simCanvas.size(); ++i) differ += v.simCanvas[i] != v.viewCanvas[i];
  EXPECT_EQ(differ, 0);
  // The same plot headless: the watching changed nothing on the virtual clock.
  const machine::MachineProfile m = Servo();
  sim::Simulator headless(sim::ConfigFromMachine(m));
  drivers::PlotResult r = testing::PlotOn(headless, drivers::ParseJob(job, "job.gcode", m), m);
  ASSERT_EQ(r.stream.stop, drivers::StopKind::Finished);
  EXPECT_EQ(headless.Report().plotSeconds, v.report.plotSeconds);
  EXPECT_EQ(headless.Report().starvationSeconds, v.report.starvationSeconds);
  EXPECT_TRUE(headless.Canvas() == v.simCanvas);
}

TEST(DeviceFollower, FollowingTheReportsDrawsTheSimulatorsPaper) {
  Viewed v = PlotWatched(testing::MakeJob(12, 40), true);
  ASSERT_EQ(v.plot.stream.stop, drivers::StopKind::Finished) << v.plot.stream.message;
  const int64_t extra = Unmatched(v.viewCanvas, v.simCanvas, v.w, v.h);
  const int64_t missing = Unmatched(v.simCanvas, v.viewCanvas, v.w, v.h);
  int64_t inked = 0;
  for (uint8_t p : v.simCanvas) inked += p <= 127;
  std::printf("follower: %lld inked pixels, %lld extra and %lld missing beyond 1 px\n",
              static_cast<long long>(inked), static_cast<long long>(extra),
              static_cast<long long>(missing));
  EXPECT_GT(inked, 10000);
  EXPECT_EQ(extra, 0);
  EXPECT_EQ(missing, 0);
}

TEST(PlotControls, SpaceHoldsAndResumesThroughTheProtocol) {
  int holdAt = -1;
  Viewed v =
      PlotWatched(testing::MakeJob(13, 30), false,
                  [&](const drivers::PlotProgress& p, viewer::PlotControls& c) {
                    if (p.linesAcked >= 100 && holdAt < 0) {
                      holdAt = static_cast<int>(p.linesAcked);
                      c.holdWanted = true;
                    }
                    if (c.holdWanted && p.hasStatus && p.status.state.rfind("Hold:0", 0) == 0)
                      c.holdWanted = false;  // resume once the hold is complete
                  });
  ASSERT_EQ(v.plot.stream.stop, drivers::StopKind::Finished) << v.plot.stream.message;
  EXPECT_TRUE(v.sawHold);
  Viewed plain = PlotWatched(testing::MakeJob(13, 30), false);
  EXPECT_GT(v.report.plotSeconds, plain.report.plotSeconds);  // the hold took time
  EXPECT_EQ(Unmatched(v.simCanvas, plain.simCanvas, v.w, v.h), 0);
  EXPECT_EQ(Unmatched(plain.simCanvas, v.simCanvas, v.w, v.h), 0);
}

TEST(PlotControls, AbortLiftsThePenAndStopsAsCtrlCDoes) {
  Viewed v = PlotWatched(testing::MakeJob(14, 30), false,
                         [&](const drivers::PlotProgress& p, viewer::PlotControls& c) {
                           if (p.linesAcked >= 150) c.abort = true;
                         });
  EXPECT_EQ(v.plot.stream.stop, drivers::StopKind::Aborted) << v.plot.stream.message;
  EXPECT_LT(v.plot.jobAcked, 400);
  EXPECT_GE(v.plot.jobAcked, 150);
}

TEST(PaceTransport, VirtualTimeNeverRunsAheadOfTheFactor) {
  const machine::MachineProfile m = Servo();
  sim::Simulator device(sim::ConfigFromMachine(m));
  std::unique_ptr<drivers::Transport> raw = drivers::OpenSimulator(device);
  std::atomic<double> factor{50};
  int reads = 0;
  std::unique_ptr<drivers::Transport> paced = viewer::PaceTransport(*raw, factor, [&] { ++reads; });
  uint8_t buf[256];
  const double wall0 = SteadySeconds(), virtual0 = paced->Now();
  while (paced->Now() - virtual0 < 5.0) {
    paced->Read(buf, sizeof buf, paced->Now() + 0.2);
    // By construction: at most factor x wall seconds (and one inner read's step) of virtual time.
    ASSERT_LE(paced->Now() - virtual0, 50 * (SteadySeconds() - wall0) + 0.01);
  }
  EXPECT_GT(reads, 0);
  factor = 0;  // as fast as it goes: a long wait passes at once on the virtual clock
  const double before = paced->Now();
  paced->Read(buf, sizeof buf, before + 1000);
  EXPECT_GE(paced->Now(), before + 1000 - 1e-6);
}

TEST(JobArea, AJobLeavingTheAreaIsRefusedNamingItsLine) {
  const machine::MachineProfile m = Servo();
  EXPECT_NO_THROW(
      drivers::CheckJobExtent(drivers::ParseJob(testing::MakeJob(1, 5), "ok.gcode", m), m, ""));
  try {
    drivers::CheckJobExtent(
        drivers::ParseJob("G21\nG90\nG0 X10 Y10\nG1 X250 Y10 F3000\n", "big.gcode", m), m, "");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("big.gcode:4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside the drawable area"), std::string::npos);
  }
}

}  // namespace
}  // namespace penrelief
