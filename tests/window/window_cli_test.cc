// The simulator window end to end, the real binary under xvfb-run: its last
// frame against the headless ink PNG, a device followed through a pty,
// closing the window and Esc mid-plot (real X events), and the refusals
// before a plot starts (no DISPLAY, a job off the area).
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>
#include <numbers>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>

#include "core/atomic_file.h"
#include "core/png_io.h"
#include "tests/support/jobs.h"
#include "tests/support/served.h"
#include "viewer/frame_compare.h"
#include "viewer/plot_window.h"

// Xlib last: its macros (None, Bool, Status) would break the headers above.
// clang-format off
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <X11/keysym.h>
// clang-format on

namespace penrelief {
namespace {

using testing::RunPenrelief;
using testing::Scratch;

// Pen-up travel, arcs of short segments (0.8 mm chords) and dwells.
std::string SyntheticJob() {
  std::string g = "G21\nG90\nM5\nG4 P0.15\n";
  char buf[96];
  uint32_t seed = 3;
  auto next = [&] { return (seed = seed * 1664525u + 1013904223u) / 4294967296.0; };
  for (int k = 0; k < 12; ++k) {
    const double cx = 40 + 130 * next(), cy = 40 + 210 * next(), r = 5 + 25 * next();
    std::snprintf(buf, sizeof buf, "G0 X%.3f Y%.3f\nM3 S1000\nG4 P0.15\n", cx + r, cy);
    g += buf;
    const int n = static_cast<int>(2 * std::numbers::pi * r / 0.8);
    for (int i = 1; i <= n; ++i) {
      const double a = 2 * std::numbers::pi * 0.8 * i / n;
      std::snprintf(buf, sizeof buf, "G1 X%.3f Y%.3f F3000\n", cx + r * std::cos(a),
                    cy + r * std::sin(a));
      g += buf;
    }
    std::snprintf(buf, sizeof buf, "G4 P0.3\nG1 X%.3f Y%.3f\nM5\nG4 P0.15\n", cx, cy);
    g += buf;
  }
  return g + "G0 X0 Y0\n";
}

viewer::InkComparison Compare(const std::string& shot, const std::string& png) {
  Image frame = DecodePng(ReadFile(shot), shot), canvas = DecodePng(ReadFile(png), png);
  return viewer::CompareInk(frame, canvas, 210, 297);
}

TEST(SimWindow, LastFrameMatchesTheHeadlessInk) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  Scratch dir;
  const std::string job = dir.Write("synth.gcode", SyntheticJob());
  auto w = RunPenrelief({"simulate", job, "--window", "--exit-when-done", "--screenshot",
                         dir.File("shot.png"), "--report", dir.File("w.json")});
  ASSERT_EQ(w.exitCode, 0) << w.err;
  auto h =
      RunPenrelief({"simulate", job, "--png", dir.File("ink.png"), "--report", dir.File("h.json")});
  ASSERT_EQ(h.exitCode, 0) << h.err;
  viewer::InkComparison c = Compare(dir.File("shot.png"), dir.File("ink.png"));
  std::printf("synthetic job: window frame vs headless ink IoU %.4f (%lld / %lld inked, %dx%d)\n",
              c.iou, c.frameInked, c.canvasInked, c.width, c.height);
  EXPECT_GT(c.canvasInked, 1000);
  EXPECT_GE(c.iou, 0.97);
  // The window changed nothing in the plot itself (virtual clock).
  EXPECT_EQ(ReadFile(dir.File("w.json")), ReadFile(dir.File("h.json")));
}

TEST(SimWindow, FollowsADeviceThroughAPty) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  Scratch dir;
  const std::string job = dir.Write("synth.gcode", SyntheticJob());
  test::Served server({"--once", "--speed", "0", "--png", dir.File("pty.png")});
  const std::string& device = server.Device();
  ASSERT_EQ(device.rfind("/dev/pts/", 0), 0u) << device;
  auto r = RunPenrelief({"plot", job, "--port", device, "--window", "--exit-when-done",
                         "--screenshot", dir.File("shot.png")});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  ASSERT_EQ(server.Wait(), 0);
  viewer::InkComparison c = Compare(dir.File("shot.png"), dir.File("pty.png"));
  std::printf("followed through a pty: window frame vs the simulator's ink IoU %.4f\n", c.iou);
  EXPECT_GT(c.canvasInked, 1000);
  EXPECT_GE(c.iou, 0.97);
}

// The window titled "penrelief: ..." on the display, waited for up to `s` seconds.
Window FindWindow(Display* d, double s) {
  for (int tries = 0; tries < s * 20; ++tries) {
    Window root = DefaultRootWindow(d), parent, *kids = nullptr;
    unsigned n = 0;
    if (XQueryTree(d, root, &root, &parent, &kids, &n)) {
      for (unsigned i = 0; i < n; ++i) {
        char* name = nullptr;
        if (XFetchName(d, kids[i], &name) && name) {
          const bool ours = std::strncmp(name, "penrelief: ", 11) == 0;
          XFree(name);
          if (ours) {
            Window w = kids[i];
            XFree(kids);
            return w;
          }
        }
      }
      if (kids) XFree(kids);
    }
    usleep(50000);
  }
  return 0;
}

// A key press sent to the window, as the keyboard would.
void PressKey(Display* d, Window w, KeySym key) {
  XEvent e{};
  e.xkey.type = KeyPress;
  e.xkey.display = d;
  e.xkey.window = w;
  e.xkey.root = DefaultRootWindow(d);
  e.xkey.same_screen = True;
  e.xkey.keycode = XKeysymToKeycode(d, key);
  XSendEvent(d, w, True, KeyPressMask, &e);
  XFlush(d);
}

// Starts `simulate JOB --window --speed 1` (real time), then does `act` to its window.
testing::RunResult InterruptMidPlot(const std::function<void(Display*, Window)>& act) {
  Scratch dir;
  const std::string job = dir.Write("synth.gcode", SyntheticJob());
  const std::string out = dir.File("out.txt"), err = dir.File("err.txt");
  const pid_t pid = fork();
  if (pid == 0) {
    freopen(out.c_str(), "w", stdout);
    freopen(err.c_str(), "w", stderr);
    test::ExecPenrelief({"simulate", job, "--window", "--speed", "1"});
  }
  Display* d = XOpenDisplay(nullptr);
  testing::RunResult r;
  if (!d) return r;
  Window w = FindWindow(d, 20);
  EXPECT_NE(w, 0u) << "the window never appeared";
  usleep(1500000);  // mid-plot: the job takes 50 s at 1x
  if (w) act(d, w);
  XCloseDisplay(d);
  int status = 0;
  waitpid(pid, &status, 0);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadFile(out);
  r.err = ReadFile(err);
  return r;
}

TEST(SimWindow, ClosingTheWindowMidPlotIsEsc) {
  testing::RunResult r = InterruptMidPlot([](Display* d, Window w) {
    XEvent e{};
    e.xclient.type = ClientMessage;
    e.xclient.window = w;
    e.xclient.message_type = XInternAtom(d, "WM_PROTOCOLS", False);
    e.xclient.format = 32;
    e.xclient.data.l[0] = static_cast<long>(XInternAtom(d, "WM_DELETE_WINDOW", False));
    e.xclient.data.l[1] = CurrentTime;
    XSendEvent(d, w, False, NoEventMask, &e);
    XFlush(d);
  });
  EXPECT_EQ(r.exitCode, 130) << r.err;
  EXPECT_NE(r.err.find("aborted by the user"), std::string::npos) << r.err;
}

TEST(SimWindow, EscAbortsMidPlot) {
  testing::RunResult r = InterruptMidPlot([](Display* d, Window w) { PressKey(d, w, XK_Escape); });
  EXPECT_EQ(r.exitCode, 130) << r.err;
  EXPECT_NE(r.err.find("aborted by the user"), std::string::npos) << r.err;
}

// A two-pen job in the simulator window: at the pen change the window asks
// for the pen and waits; Enter goes on.
TEST(SimWindow, ThePenChangeWaitsInTheWindowForEnter) {
  Scratch dir;
  const std::string profile =
      dir.Write("pens.toml", "extends = \"" PENRELIEF_SOURCE_DIR
                             "/machines/grbl_servo_a4.toml\"\nname = \"two pens\"\n"
                             "[[pens]]\nname = \"black\"\nwidth_mm = 0.3\n"
                             "[[pens]]\nname = \"blue\"\nwidth_mm = 0.5\ncolor = \"#1f5fbf\"\n");
  const std::string job = dir.Write(
      "two.gcode",
      "; penrelief toolpath for two pens\nG21 G90\nM5\nG4 P0.150\n"
      "; penrelief pen 1/2 'black' 0.3 mm #000000\n"
      "G0 X20 Y20\nM3 S1000\nG4 P0.150\nG1 X100 Y20 F3000\nM5\nG4 P0.150\nG0 X0 Y0\n"
      "; penrelief pen 2/2 'blue' 0.5 mm #1f5fbf\nM0\n"
      "G0 X20 Y40\nM3 S1000\nG4 P0.150\nG1 X100 Y40 F3000\nM5\nG4 P0.150\nG0 X0 Y0\nM2\n");
  const std::string out = dir.File("out.txt"), err = dir.File("err.txt");
  const pid_t pid = fork();
  if (pid == 0) {
    freopen(out.c_str(), "w", stdout);
    freopen(err.c_str(), "w", stderr);
    alarm(120);  // a window that never answers must not hang the suite
    test::ExecPenrelief({"simulate", job, "--machine", profile, "--window", "--exit-when-done",
                         "--report", dir.File("r.json")});
  }
  Display* d = XOpenDisplay(nullptr);
  ASSERT_NE(d, nullptr);
  Window w = FindWindow(d, 20);
  EXPECT_NE(w, 0u) << "the window never appeared";
  // The first pen's stroke takes under 3 s as fast as the window goes; then
  // the plot waits at the change, whatever time passes.
  usleep(6000000);
  int status = 0;
  EXPECT_EQ(waitpid(pid, &status, WNOHANG), 0) << "the plot did not wait: " << ReadFile(err);
  if (w) PressKey(d, w, XK_Return);
  XCloseDisplay(d);
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << ReadFile(err);
  const std::string report = ReadFile(dir.File("r.json"));
  EXPECT_NE(report.find("\"pen_changes\": 1"), std::string::npos) << report;
  EXPECT_NE(report.find("\"name\": \"blue\""), std::string::npos) << report;
}

TEST(SimWindow, NoDisplayIsOneLineNamingDisplayBeforeThePlot) {
  Scratch dir;
  const std::string job = dir.Write("synth.gcode", SyntheticJob());
  const std::string display = std::getenv("DISPLAY") ? std::getenv("DISPLAY") : "";
  unsetenv("DISPLAY");
  auto r = RunPenrelief({"plot", job, "--sim", "--window", "--report", dir.File("r.json")});
  // A job off the area is refused before the window (and its display) is tried.
  auto off =
      RunPenrelief({"simulate", dir.Write("big.gcode", "G21\nG90\nG0 X300 Y10\n"), "--window"});
  if (!display.empty()) setenv("DISPLAY", display.c_str(), 1);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("DISPLAY"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.out, "");  // nothing plotted
  EXPECT_FALSE(test::FileExists(dir.File("r.json")));
  EXPECT_EQ(off.exitCode, 1);
  EXPECT_NE(off.err.find("outside the drawable area"), std::string::npos) << off.err;
  EXPECT_EQ(off.err.find("DISPLAY"), std::string::npos) << off.err;
}

// `plot JOB --port DEV --preview --exit-when-done` with a terminal (a pty)
// that answers `answer` to the question; returns the exit code and the output.
std::pair<int, std::string> PreviewWithAnswer(const std::string& job, const std::string& device,
                                              const std::string& answer) {
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  if (pid == 0) {
    test::ExecPenrelief({"plot", job, "--port", device, "--preview", "--exit-when-done"});
  }
  std::string seen;
  bool answered = false;
  char buf[256];
  for (;;) {
    const ssize_t n = read(master, buf, sizeof buf);
    if (n <= 0) break;
    seen.append(buf, static_cast<size_t>(n));
    if (!answered && seen.find("[y/N]") != std::string::npos) {
      const std::string line = answer + "\n";
      EXPECT_EQ(write(master, line.data(), line.size()), static_cast<ssize_t>(line.size()));
      answered = true;
    }
  }
  int status = 0;
  waitpid(pid, &status, 0);
  close(master);
  EXPECT_TRUE(answered) << seen;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, seen};
}

TEST(SimWindow, PreviewThenYesPlotsOnTheDevice) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  Scratch dir;
  const std::string job = dir.Write("synth.gcode", SyntheticJob());
  test::Served server({"--once", "--speed", "0", "--report", dir.File("server.json")});
  ASSERT_EQ(server.Device().rfind("/dev/pts/", 0), 0u) << server.Device();
  auto [code, out] = PreviewWithAnswer(job, server.Device(), "y");
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("plotted"), std::string::npos) << out;
  EXPECT_EQ(server.Wait(), 0);
  const std::string report = ReadFile(dir.File("server.json"));
  const std::string text = SyntheticJob();
  const auto lines = std::count(text.begin(), text.end(), '\n');
  EXPECT_NE(report.find("\"lines_received\": " + std::to_string(lines) + ","), std::string::npos)
      << report;
}

TEST(SimWindow, PreviewThenNoSendsNothing) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run -a";
  Scratch dir;
  const std::string job = dir.Write("synth.gcode", SyntheticJob());
  test::Served server({"--once", "--speed", "0", "--report", dir.File("server.json")});
  ASSERT_EQ(server.Device().rfind("/dev/pts/", 0), 0u) << server.Device();
  auto [code, out] = PreviewWithAnswer(job, server.Device(), "n");
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("was not sent"), std::string::npos) << out;
  server.Stop();
  const std::string report = ReadFile(dir.File("server.json"));
  EXPECT_NE(report.find("\"lines_received\": 0,"), std::string::npos) << report;
}

TEST(SimWindow, KeysMapToTheirActions) {
  using viewer::WindowKey;
  EXPECT_EQ(viewer::KeyAction('1'), viewer::WindowKey::Speed1);  // GLFW's keys are ASCII for these
  EXPECT_EQ(viewer::KeyAction('2'), viewer::WindowKey::Speed10);
  EXPECT_EQ(viewer::KeyAction('3'), viewer::WindowKey::Speed100);
  EXPECT_EQ(viewer::KeyAction('4'), viewer::WindowKey::SpeedMax);
  EXPECT_EQ(viewer::KeyAction(' '), viewer::WindowKey::Hold);
  EXPECT_EQ(viewer::KeyAction('T'), viewer::WindowKey::Travel);
  EXPECT_EQ(viewer::KeyAction(256), viewer::WindowKey::Abort);    // GLFW_KEY_ESCAPE
  EXPECT_EQ(viewer::KeyAction(257), viewer::WindowKey::Confirm);  // GLFW_KEY_ENTER
  EXPECT_EQ(static_cast<int>(viewer::KeyAction('Q')), 0);  // WindowKey::None (Xlib's None hides it)
}

TEST(SimWindow, WindowOptionsNeedTheWindow) {
  auto r = RunPenrelief({"simulate", "x.gcode", "--exit-when-done"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--window"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace penrelief
