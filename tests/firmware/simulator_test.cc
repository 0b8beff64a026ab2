// The virtual plotter: timing against the offline estimate, ink against a
// direct rasterization, the wire and its faults, and the pty endpoint with a
// plain termios sender in another process.
#include <fcntl.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "firmware_host/estimate.h"
#include "simulator/pty_server.h"
#include "simulator/simulator.h"
#include "tests/support/served.h"

namespace penrelief::sim {
namespace {

std::string Read(Simulator& sim) {
  std::string s;
  uint8_t buf[256];
  size_t n;
  while ((n = sim.HostRead(buf, sizeof buf)) > 0) s.append(reinterpret_cast<char*>(buf), n);
  return s;
}

void Write(Simulator& sim, const std::string& s) {
  sim.HostWrite(reinterpret_cast<const uint8_t*>(s.data()), s.size());
}

// GRBL's character-counting stream: keep at most rx bytes unacknowledged.
// Returns the replies; `pauseSeconds` waits after every ok (a slow sender).
std::string Stream(Simulator& sim, const std::string& job, int rx = 128, double pauseSeconds = 0) {
  std::vector<std::string> lines;
  size_t pos = 0;
  while (pos < job.size()) {
    size_t end = job.find('\n', pos);
    if (end == std::string::npos) end = job.size();
    lines.push_back(job.substr(pos, end - pos) + "\n");
    pos = end + 1;
  }
  std::vector<size_t> inFlight;
  size_t next = 0, used = 0, acked = 0;
  std::string replies, pending;
  while (acked < lines.size() && sim.LinkUp()) {
    while (next < lines.size() && used + lines[next].size() <= static_cast<size_t>(rx)) {
      Write(sim, lines[next]);
      used += lines[next].size();
      inFlight.push_back(lines[next].size());
      ++next;
    }
    sim.Advance(0.001);
    pending += Read(sim);
    size_t eol;
    while ((eol = pending.find("\r\n")) != std::string::npos) {
      std::string reply = pending.substr(0, eol);
      pending.erase(0, eol + 2);
      replies += reply + "\n";
      if (reply == "ok" || reply.rfind("error:", 0) == 0) {
        used -= inFlight[acked++];
        if (pauseSeconds > 0) sim.Advance(pauseSeconds);
      }
    }
  }
  for (int i = 0; i < 100000 && sim.Report().plotSeconds <= 0; ++i) sim.Advance(0.01);
  sim.Advance(1.0);
  return replies + pending;
}

struct Stroke {
  std::vector<double> x, y;
};

// Wiggly strokes of short segments, as the toolpath stage emits them.
std::vector<Stroke> SyntheticStrokes(int count, int segments, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Stroke> strokes;
  for (int s = 0; s < count; ++s) {
    Stroke st;
    double x = 20 + 160 * u(rng), y = 20 + 250 * u(rng), heading = 6.283 * u(rng);
    for (int i = 0; i <= segments; ++i) {
      st.x.push_back(x);
      st.y.push_back(y);
      heading += 0.6 * (u(rng) - 0.5);
      double step = 0.3 + 0.7 * u(rng);
      x = std::fmin(200, std::fmax(5, x + step * std::cos(heading)));
      y = std::fmin(290, std::fmax(5, y + step * std::sin(heading)));
    }
    strokes.push_back(st);
  }
  return strokes;
}

std::string JobFor(const std::vector<Stroke>& strokes) {
  std::string job = "G21 G90\n";
  char buf[96];
  for (const Stroke& s : strokes) {
    std::snprintf(buf, sizeof buf, "G0 X%.3f Y%.3f\nM3 S1000\nG4 P0.15\n", s.x[0], s.y[0]);
    job += buf;
    for (size_t i = 1; i < s.x.size(); ++i) {
      std::snprintf(buf, sizeof buf, "G1 X%.3f Y%.3f F3000\n", s.x[i], s.y[i]);
      job += buf;
    }
    job += "M5\nG4 P0.15\n";
  }
  return job + "G0 X0 Y0\nM2\n";
}

TEST(Simulator, BannerArrivesAtTheBaudRate) {
  Simulator sim{SimConfig()};
  const std::string banner = "\r\nGrbl 1.1h ['$' for help]\r\n";
  sim.Advance(10.0 * (banner.size() - 1) / 115200);
  EXPECT_EQ(Read(sim), banner.substr(0, banner.size() - 1));
  sim.Advance(10.0 / 115200);
  EXPECT_EQ(Read(sim), "\n");
}

TEST(Simulator, PlotTimeAgreesWithEstimate) {
  SimConfig c;
  std::string job = JobFor(SyntheticStrokes(60, 60, 7));
  fw::EstimateResult est = fw::EstimateProgram(c.firmware, job.data(), job.size());
  ASSERT_EQ(est.errorCode, 0);
  Simulator sim(c);
  Read(sim);
  std::string replies = Stream(sim, job);
  SimReport r = sim.Report();
  EXPECT_EQ(replies.find("error"), std::string::npos);
  EXPECT_EQ(r.errorReplies, 0);
  EXPECT_EQ(r.bytesLost, 0);
  EXPECT_EQ(r.linesReceived, est.lines);
  EXPECT_EQ(r.penLifts, 60);
  EXPECT_NEAR(r.penDownMm, est.penDownMm, 1e-6);
  EXPECT_NEAR(r.penUpMm, est.penUpMm, 1e-6);
  double rel = std::fabs(r.plotSeconds - est.seconds) / est.seconds;
  EXPECT_LT(rel, 0.01) << r.plotSeconds << " vs " << est.seconds;
  std::printf("%lld lines: simulator %.3f s, estimate %.3f s (%.3f%%), starved %.3f s\n",
              static_cast<long long>(r.linesReceived), r.plotSeconds, est.seconds, 100 * rel,
              r.starvationSeconds);
  RecordProperty("sim_vs_estimate_rel", std::to_string(rel));
}

TEST(Simulator, InkMatchesDirectRasterization) {
  SimConfig c;
  c.canvasWidthMm = 210;
  c.canvasHeightMm = 297;
  std::vector<Stroke> strokes = SyntheticStrokes(25, 80, 3);
  Stroke square;
  square.x = {50, 150, 150, 50, 50};
  square.y = {50, 50, 150, 150, 50};
  strokes.push_back(square);
  Simulator sim(c);
  Stream(sim, JobFor(strokes));
  ASSERT_EQ(sim.Report().errorReplies, 0);
  // The reference: pixel centres within half the pen's width of a stroke
  // (machine y up, the canvas row 0 at the top).
  const int w = sim.CanvasWidthPx(), h = sim.CanvasHeightPx();
  ASSERT_EQ(w, 2100);
  ASSERT_EQ(h, 2970);
  std::vector<uint8_t> ref(static_cast<size_t>(w) * h, 255);
  const double r = c.penWidthMm / 2, ppm = c.canvasPxPerMm;
  for (const Stroke& s : strokes) {
    for (size_t i = 0; i + 1 < s.x.size(); ++i) {
      double ax = s.x[i], ay = 297 - s.y[i], bx = s.x[i + 1], by = 297 - s.y[i + 1];
      double len = std::hypot(bx - ax, by - ay);
      int steps = std::max(1, static_cast<int>(len / 0.01));
      for (int k = 0; k <= steps; ++k) {
        double px = ax + (bx - ax) * k / steps, py = ay + (by - ay) * k / steps;
        for (int yy = static_cast<int>((py - r) * ppm) - 1; yy <= (py + r) * ppm + 1; ++yy)
          for (int xx = static_cast<int>((px - r) * ppm) - 1; xx <= (px + r) * ppm + 1; ++xx) {
            if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
            double dx = (xx + 0.5) / ppm - px, dy = (yy + 0.5) / ppm - py;
            // A centre exactly on the rim is outside (ink.h).
            if (dx * dx + dy * dy < r * r * (1 - 1e-9)) ref[static_cast<size_t>(yy) * w + xx] = 0;
          }
      }
    }
  }
  const std::vector<uint8_t>& ink = sim.Canvas();
  long long both = 0, either = 0;
  for (size_t i = 0; i < ink.size(); ++i) {
    bool a = ink[i] == 0, b = ref[i] == 0;
    both += a && b;
    either += a || b;
  }
  double iou = static_cast<double>(both) / static_cast<double>(either);
  EXPECT_GE(iou, 0.98);
  std::printf("ink IoU %.4f over %lld pixels\n", iou, either);
  RecordProperty("ink_iou", std::to_string(iou));
}

TEST(Simulator, OverflowIsLostAndCounted) {
  Simulator sim{SimConfig()};
  std::string burst;
  // 40 slow moves at once: 15 fill the planner, 128 bytes the buffer, the rest is lost.
  for (int i = 1; i <= 40; ++i) burst += "G1 X" + std::to_string(10 + i) + " F100\n";
  Write(sim, burst);
  sim.Advance(0.2);
  SimReport r = sim.Report();
  EXPECT_GT(r.bytesLost, 100);
  EXPECT_LT(r.linesReceived, 40);
}

TEST(Simulator, SlowSenderStarvesThePlanner) {
  std::string job = "G1 F3000\n";
  for (int i = 1; i <= 20; ++i) job += "G1 X" + std::to_string(i) + "\n";
  Simulator fast{SimConfig()};
  Stream(fast, job);
  Simulator slow{SimConfig()};
  Stream(slow, job, 128, 0.2);
  EXPECT_LT(fast.Report().starvationSeconds, 0.01);
  EXPECT_GT(slow.Report().starvationSeconds, 1.0);
  EXPECT_GT(slow.Report().plotSeconds, fast.Report().plotSeconds + 1.0);
}

TEST(Faults, DropAfterLinesAndReconnect) {
  SimConfig c;
  c.faults.dropAfterLines = 3;
  Simulator sim(c);
  Stream(sim, "G21\nG90\nG0 X5\nG0 X6\nG0 X7\n");
  EXPECT_FALSE(sim.LinkUp());
  EXPECT_EQ(sim.Report().linesReceived, 3);
  Write(sim, "G0 X9\n");
  sim.Advance(0.5);
  EXPECT_EQ(sim.Report().linesReceived, 3);
  sim.Reconnect();
  EXPECT_TRUE(sim.LinkUp());
  sim.Advance(0.1);
  EXPECT_EQ(Read(sim), "\r\nGrbl 1.1h ['$' for help]\r\n");
  Write(sim, "?");
  sim.Advance(0.1);
  EXPECT_EQ(Read(sim), "<Idle|MPos:5.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n");
}

TEST(Faults, DropAfterBytes) {
  SimConfig c;
  c.faults.dropAfterBytes = 10;
  Simulator sim(c);
  Write(sim, "G0 X5 Y5\nG0 X6\n");
  sim.Advance(0.5);
  EXPECT_FALSE(sim.LinkUp());
  EXPECT_EQ(sim.Report().linesReceived, 1);
}

TEST(Faults, ErrorOnLineSkipsIt) {
  SimConfig c;
  c.faults.errorOnLine = 2;
  c.faults.errorCode = 33;
  Simulator sim(c);
  sim.Advance(0.01);
  Read(sim);
  std::string replies = Stream(sim, "G21\nG0 X50\nG0 Y5\n");
  EXPECT_EQ(replies, "ok\nerror:33\nok\n");
  Write(sim, "?");
  sim.Advance(0.1);
  EXPECT_EQ(Read(sim), "<Idle|MPos:0.000,5.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n");
}

TEST(Faults, AlarmOnLine) {
  SimConfig c;
  c.faults.alarmOnLine = 2;
  c.faults.alarmCode = 1;
  Simulator sim(c);
  sim.Advance(0.01);
  Read(sim);
  Write(sim, "G0 X50\nG0 Y50\n");
  sim.Advance(1.0);
  EXPECT_EQ(Read(sim), "ok\r\nALARM:1\r\n[MSG:Reset to continue]\r\n");
  EXPECT_EQ(sim.Report().alarms, 1);
  Write(sim, "\x18");
  sim.Advance(0.1);
  EXPECT_EQ(Read(sim), "\r\nGrbl 1.1h ['$' for help]\r\n[MSG:'$H'|'$X' to unlock]\r\n");
}

TEST(Faults, SlowRepliesAndSilence) {
  SimConfig c;
  c.faults.replyDelaySeconds = 0.5;
  Simulator slow(c);
  slow.Advance(0.4);
  EXPECT_EQ(Read(slow), "");
  slow.Advance(0.2);
  EXPECT_EQ(Read(slow), "\r\nGrbl 1.1h ['$' for help]\r\n");
  c.faults = Faults();
  c.faults.silent = true;
  Simulator mute(c);
  Write(mute, "G0 X5\n?");
  mute.Advance(1.0);
  EXPECT_EQ(Read(mute), "");
  EXPECT_EQ(mute.Report().linesReceived, 1);
}

// A reply line leaves the served plotter in one write, so a sender that waits
// for it wakes once, not once a byte (the bytes arrive at the baud rate in
// virtual time, one event each).
TEST(Pty, EachReplyLineGoesOutInOneWrite) {
  Simulator sim{SimConfig()};
  PtyServer server;
  std::string error;
  ASSERT_TRUE(server.Open(&error)) << error;
  constexpr int kLines = 20;
  pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const int fd = test::OpenRawTty(server.DevicePath());
    if (fd < 0) _exit(10);
    std::string got, all;
    char buf[256];
    auto readUntil = [&](const std::string& end) {
      got.clear();
      while (got.size() < end.size() ||
             got.compare(got.size() - end.size(), end.size(), end) != 0) {
        const ssize_t n = read(fd, buf, sizeof buf);
        if (n <= 0) _exit(12);
        got.append(buf, static_cast<size_t>(n));
      }
    };
    readUntil("help]\r\n");
    for (int i = 0; i < kLines; ++i) {  // send and wait: one line, its ok
      const std::string line = "G1X" + std::to_string(i + 1) + "F3000\n";
      if (write(fd, line.data(), line.size()) < 0) _exit(11);
      readUntil("ok\r\n");
      all += got;
    }
    close(fd);
    _exit(all.size() == kLines * 4u ? 0 : 13);
  }
  ServeOptions serve;
  serve.speed = 0;
  serve.once = true;
  server.Serve(sim, serve);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(sim.Report().okReplies, kLines);
  // The banner's two lines in one write (nothing waits on the client
  // between them), then an ok a line: never a byte a write.
  EXPECT_EQ(server.Stats().writes, 1 + kLines);
}

TEST(Pty, PlainTermiosSenderInAnotherProcess) {
  Simulator sim{SimConfig()};
  PtyServer server;
  std::string error;
  ASSERT_TRUE(server.Open(&error)) << error;
  ASSERT_EQ(server.DevicePath().rfind("/dev/pts/", 0), 0u);
  pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const int fd = test::OpenRawTty(server.DevicePath());
    if (fd < 0) _exit(10);
    const char* job = "G21 G90\nG0 X10 Y5\nG4 P0.01\n";
    if (write(fd, job, std::strlen(job)) < 0) _exit(11);
    std::string got;
    char buf[256];
    int oks = 0;
    for (int i = 0; i < 2000 && oks < 3; ++i) {
      ssize_t n = read(fd, buf, sizeof buf);
      if (n <= 0) _exit(12);
      got.append(buf, static_cast<size_t>(n));
      oks = 0;
      for (size_t p = got.find("ok\r\n"); p != std::string::npos; p = got.find("ok\r\n", p + 1))
        ++oks;
    }
    bool banner = got.find("Grbl 1.1h ['$' for help]") != std::string::npos;
    close(fd);
    _exit(oks == 3 && banner ? 0 : 13);
  }
  ServeOptions serve;
  serve.speed = 0;
  serve.once = true;  // until the child closes the device
  server.Serve(sim, serve);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(sim.Report().linesReceived, 3);
  EXPECT_EQ(sim.Report().okReplies, 3);
}

}  // namespace
}  // namespace penrelief::sim
