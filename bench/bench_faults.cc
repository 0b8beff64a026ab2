// The served plotter under faults, and its speed: plot_a4's job (rendered and
// toolpathed by the binary) through `penrelief plot --port` against a
// persistent served plotter in this process, on a real pty.
//
// Speed: the same job in process (`plot --sim`'s path) and through the pty at
// --speed 0, with the link's own cost measured apart over a pty pair: a
// ping-pong for each round trip the served run held its clock for, and a
// character-counting stream to a device that answers at once for the rest.
//
// Faults, seeded: the sender SIGKILLed, random bytes either way, the device
// closing and reopening its port, a feed hold then cycle start, overrides,
// and a soft reset while it moves. After each stop the campaign resumes as a
// user would (`--resume`, or `--resume --from-line N` where plot asks for it
// after checking that the plain resume is refused). Each fault's ink is
// judged against the uninterrupted run's pen trace: where the device went on
// after a recovery, along the reference's pen-down length, against where it
// was before; strokes not on the reference are stray.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include "bench/bench.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/segment.h"
#include "core/timer.h"
#include "drivers/gcode_job.h"
#include "drivers/journal.h"
#include "drivers/plot.h"
#include "drivers/transport.h"
#include "machine/profile.h"
#include "simulator/machine_config.h"
#include "simulator/pty_server.h"
#include "simulator/simulator.h"

namespace penrelief::bench {
namespace {

enum Kind { kKill, kNoiseIn, kNoiseOut, kLinkDrop, kHold, kOverride, kReset, kKinds };
const char* kKindNames[] = {"sender SIGKILLed",         "random bytes to the device",
                            "random bytes to the host", "link closed by the device",
                            "feed hold, then resume",   "override changed",
                            "soft reset while moving"};

std::string Slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// `penrelief ARGS` with its stderr to `errPath`; returns the pid.
pid_t Spawn(const std::vector<std::string>& args, const std::string& errPath) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int e = open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int in = open("/dev/null", O_RDONLY);
    dup2(in, 0), dup2(e, 2), dup2(e, 1);
    setsid();
    std::vector<std::string> all = {PENRELIEF_BINARY};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(PENRELIEF_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

// A waited-for process's exit code: its status, or 128 + the signal that ended it.
int ExitCode(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return ExitCode(status);
}

// The reference's pen-down path, for finding a point's place along it.
class ReferencePath {
 public:
  explicit ReferencePath(const std::vector<sim::TracePolyline>& trace) {
    for (const sim::TracePolyline& p : trace)
      for (size_t i = 0; i + 1 < p.x.size(); ++i) {
        Seg s{p.x[i], p.y[i], p.x[i + 1], p.y[i + 1], length_};
        length_ += std::hypot(s.x1 - s.x0, s.y1 - s.y0);
        const int id = static_cast<int>(segs_.size());
        segs_.push_back(s);
        for (auto [cx, cy] : Cells(s)) grid_[Key(cx, cy)].push_back(id);
      }
  }
  double Length() const { return length_; }
  // Where (x, y) lies along the path within `tol` mm, nearest to `hint`; -1: not on it.
  double Locate(double x, double y, double hint, double tol = 0.05) const {
    double best = -1, bestGap = 1e300;
    auto it = grid_.find(Key(Cell(x), Cell(y)));
    if (it == grid_.end()) return -1;
    for (int id : it->second) {
      const Seg& s = segs_[static_cast<size_t>(id)];
      double t = 0;
      if (SegmentDistance(x, y, s.x0, s.y0, s.x1, s.y1, &t) > tol) continue;
      const double at = s.s + t * std::hypot(s.x1 - s.x0, s.y1 - s.y0);
      if (std::fabs(at - hint) < bestGap) bestGap = std::fabs(at - hint), best = at;
    }
    return best;
  }

 private:
  struct Seg {
    double x0, y0, x1, y1, s;
  };
  static int Cell(double v) { return static_cast<int>(std::floor(v)); }
  static int64_t Key(int cx, int cy) {
    return (static_cast<int64_t>(cx) << 32) ^ (cy & 0xffffffff);
  }
  static std::vector<std::pair<int, int>> Cells(const Seg& s) {
    std::vector<std::pair<int, int>> out;
    for (int cx = Cell(std::min(s.x0, s.x1) - 0.1); cx <= Cell(std::max(s.x0, s.x1) + 0.1); ++cx)
      for (int cy = Cell(std::min(s.y0, s.y1) - 0.1); cy <= Cell(std::max(s.y0, s.y1) + 0.1); ++cy)
        out.push_back({cx, cy});
    return out;
  }
  std::vector<Seg> segs_;
  std::map<int64_t, std::vector<int>> grid_;
  double length_ = 0;
};

struct Fault {
  Kind kind;
  int64_t atLine = 0;         // device lines received when it was injected
  double virtualAt = 0;       // the device's clock then
  std::string outcome;        // what the plot said, or "plot went on"
  int64_t acked = 0;          // job lines acknowledged when the plot stopped
  int64_t resent = 0;         // job lines the resume sent again
  bool refusedBlind = false;  // after a lost position: the plain --resume refused
  double penDownAtRest = 0;   // the device's pen-down length when the resume began
  int64_t resumeFrom = -1;    // the job line the resume started at (from its log)
  double resumeX = 0, resumeY = 0;
  bool resumeMid = false;  // ... part way along that line, from (resumeX, resumeY)
  double excessMm = 0;     // pen-down drawn beyond the reference, since the stop before
  double doubledMm = 0, skippedMm = 0, strayMm = 0;
  double recoveryVirtual = -1;  // when the resume began (device clock); -1: no stop
};

// The served plotter on its own thread, with the fault injection its loop runs.
class Bench {
 public:
  Bench(const machine::MachineProfile& m, const std::string& link)
      : config_(sim::ConfigFromMachine(m)), device_(config_) {
    std::string error;
    if (!server_.Open(&error, link)) ThrowData("faults: " + error);
  }
  ~Bench() { Stop(); }
  void Start() {
    serve_.speed = 0;
    serve_.stop = &stop_;
    serve_.onTurn = [this] { Turn(); };
    thread_ = std::thread([this] { server_.Serve(device_, serve_); });
  }
  void Stop() {
    stop_ = 1;
    if (thread_.joinable()) thread_.join();
  }
  // Arms a device-side fault for when the device has received `line` lines.
  void Arm(Kind kind, int64_t line, uint32_t seed) {
    std::lock_guard<std::mutex> lock(mutex_);
    armed_ = {kind, line, seed, true};
    fired_ = false;
  }
  bool Fired() const { return fired_; }
  int64_t Lines() const { return lines_; }
  bool Resting() const { return resting_; }
  double VirtualNow() const { return now_; }
  double PenDownMm() const { return penDown_; }
  sim::Simulator& Device() { return device_; }  // only once stopped
  const sim::PtyServer& Server() const { return server_; }

 private:
  struct Armed {
    Kind kind = kKill;
    int64_t line = -1;
    uint32_t seed = 0;
    bool on = false;
  };
  void Turn() {
    const sim::SimReport r = device_.Report();
    lines_ = r.linesReceived;
    now_ = device_.Now();
    penDown_ = r.penDownMm;
    const std::string state = device_.Sample().state;
    resting_ = state != "Run" && state != "Jog" && state != "Home";
    if (resumeAt_ > 0 && SteadySeconds() >= resumeAt_) {
      const uint8_t c = '~';
      device_.HostWrite(&c, 1);
      resumeAt_ = 0;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (!armed_.on || lines_ < armed_.line) return;
    if (armed_.kind == kReset && state != "Run") return;  // only while it moves
    Inject(armed_);
    armed_.on = false;
    fired_ = true;
  }
  void Inject(const Armed& a) {
    std::mt19937 rng(a.seed);
    std::vector<uint8_t> bytes(1 + rng() % 3);
    for (uint8_t& b : bytes) b = static_cast<uint8_t>(rng());
    const uint8_t overrides[] = {0x91, 0x92, 0x93, 0x94, 0x96, 0x97, 0x9A, 0x9B};
    uint8_t c = 0;
    std::string error;
    switch (a.kind) {
      case kNoiseIn:
        device_.HostWrite(bytes.data(), bytes.size());
        break;
      case kNoiseOut:
        device_.InjectToHost(bytes.data(), bytes.size());
        break;
      case kLinkDrop:
        server_.Reopen(&error);
        break;
      case kHold:
        c = '!';
        device_.HostWrite(&c, 1);
        resumeAt_ = SteadySeconds() + 0.2 + 0.8 * (rng() % 1000) / 1000.0;
        break;
      case kOverride:
        c = overrides[rng() % 8];
        device_.HostWrite(&c, 1);
        break;
      case kReset:
        c = 0x18;
        device_.HostWrite(&c, 1);
        break;
      default:
        break;  // kKill: the campaign kills the sender itself
    }
  }

  sim::SimConfig config_;
  sim::Simulator device_;
  sim::PtyServer server_;
  sim::ServeOptions serve_;
  volatile std::sig_atomic_t stop_ = 0;
  std::thread thread_;
  std::mutex mutex_;
  Armed armed_;
  std::atomic<bool> fired_{false}, resting_{true};
  std::atomic<int64_t> lines_{0};
  std::atomic<double> now_{0}, penDown_{0};
  double resumeAt_ = 0;
};

constexpr char kLinkLine[] = "G1X100.000Y100.000F3000\n";

// Lines streamed with character counting (at most `rx` bytes unanswered)
// through a pty pair to a device that answers each at once, wall seconds a
// line: with rx one line long, a round trip each; with the device's buffer,
// what the link costs a line that needs no round trip of its own.
double PtyLineSeconds(int lines, int rx) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  grantpt(master), unlockpt(master);
  const int slave = open(ptsname(master), O_RDWR | O_NOCTTY);
  termios t;
  tcgetattr(master, &t), cfmakeraw(&t), tcsetattr(master, TCSANOW, &t);
  tcgetattr(slave, &t), cfmakeraw(&t), tcsetattr(slave, TCSANOW, &t);
  const pid_t device = fork();
  if (device == 0) {
    char b[512];
    for (;;) {
      const ssize_t n = read(master, b, sizeof b);
      if (n <= 0) _exit(0);
      for (ssize_t i = 0; i < n; ++i)
        if (b[i] == '\n' && write(master, "ok\r\n", 4) != 4) _exit(0);
    }
  }
  const std::string line = kLinkLine;
  const int len = static_cast<int>(line.size());
  char b[512];
  int sent = 0, acked = 0, inFlight = 0;
  const double start = SteadySeconds();
  while (acked < lines) {
    std::string out;
    while (sent < lines && inFlight + len <= rx) out += line, ++sent, inFlight += len;
    if (!out.empty() && write(slave, out.data(), out.size()) < 0) break;
    const ssize_t n = read(slave, b, sizeof b);
    if (n <= 0) break;
    for (ssize_t i = 0; i < n; ++i)
      if (b[i] == '\n') ++acked, inFlight -= len;
  }
  const double each = (SteadySeconds() - start) / lines;
  kill(device, SIGKILL);
  Wait(device);
  close(slave), close(master);
  return each;
}

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

struct Job {
  std::string path;
  drivers::GcodeJob parsed;
};

Job MakePlotA4(const std::string& dir, const machine::MachineProfile& m) {
  const std::string bin = PENRELIEF_BINARY, src = PENRELIEF_SOURCE_DIR;
  const std::string mach = src + "/machines/grbl_servo_a4.toml";
  const std::string cmd = bin + " render " + src + "/scenes/plot_a4.toml --machine " + mach +
                          " -o " + dir + "/x.svg --strokes " + dir + "/x.json >/dev/null 2>&1 && " +
                          bin + " toolpath " + dir + "/x.json --machine " + mach + " -o " + dir +
                          "/plot_a4.gcode >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) ThrowData("faults: rendering plot_a4 failed: " + cmd);
  Job j;
  j.path = dir + "/plot_a4.gcode";
  j.parsed = drivers::LoadJob(j.path, m);
  return j;
}

// The in-process reference: the uninterrupted plot, its wall time and trace.
struct Reference {
  double wallS = 0, plotS = 0, penDownMm = 0;
  std::vector<sim::TracePolyline> trace;
  std::vector<uint8_t> canvas;
};

Reference InProcess(const Job& job, const machine::MachineProfile& m) {
  sim::Simulator device(sim::ConfigFromMachine(m));
  std::unique_ptr<drivers::Transport> link = drivers::OpenSimulator(device);
  drivers::PlotOptions opt;
  opt.machine = m;
  Reference r;
  const double start = SteadySeconds();
  if (drivers::PlotJob(*link, job.parsed, opt).stream.stop != drivers::StopKind::Finished)
    ThrowData("faults: the in-process reference did not finish");
  r.wallS = SteadySeconds() - start;
  r.plotS = device.Report().plotSeconds;
  r.penDownMm = device.Report().penDownMm;
  r.trace = device.Trace();
  r.canvas = device.Canvas();
  return r;
}

// Speed: the same job through the pty at --speed 0 beside plot --sim, both as the
// command a user runs (job load and preflight included), medians of opt.runs runs.
void Speed(const Options& opt, const Job& job, const machine::MachineProfile& m,
           const Reference& ref, const std::string& dir) {
  const std::string journal = drivers::JournalPathFor(job.path), err = dir + "/speed.err";
  auto timed = [&](const std::vector<std::string>& args) {
    std::remove(journal.c_str());
    const double start = SteadySeconds();
    const int rc = Wait(Spawn(args, err));
    if (rc != 0) ThrowData("faults: plot " + args[2] + " failed: " + Slurp(err));
    return SteadySeconds() - start;
  };
  std::vector<double> inProcess, servedWall;
  int64_t differ = 0, lines = 0;
  sim::LinkStats link;
  double plotS = 0, penDownMm = 0;
  for (int r = 0; r < opt.runs; ++r) {
    inProcess.push_back(timed({"plot", job.path, "--sim"}));
    Bench served(m, dir + "/speed_link");
    served.Start();
    servedWall.push_back(timed({"plot", job.path, "--port", dir + "/speed_link"}));
    served.Stop();
    if (r + 1 < opt.runs) continue;  // the last run's link, plot and paper are reported
    link = served.Server().Stats();
    lines = served.Device().Report().linesReceived;
    plotS = served.Device().Report().plotSeconds;
    penDownMm = served.Device().Report().penDownMm;
    const std::vector<uint8_t>& canvas = served.Device().Canvas();
    differ = 0;
    for (size_t i = 0; i < canvas.size(); ++i) differ += canvas[i] != ref.canvas[i];
  }
  const double rtt = PtyLineSeconds(20000, static_cast<int>(sizeof kLinkLine - 1));
  const double perLine = PtyLineSeconds(50000, m.rxBufferBytes);
  // A held line pays a whole round trip; every other line the streamed cost.
  const int64_t streamed = std::max<int64_t>(0, lines - link.holds);
  const double linkCost = static_cast<double>(link.holds) * rtt +
                          static_cast<double>(streamed) * perLine + link.graceExpired * 0.25;
  const double plotSim = Median(inProcess);
  Table t({"run", "wall s", "plot s (virtual)", "pen down mm", "pixels unlike in-process"});
  t.Add({"plot --sim (in process)", Fmt("%.2f", plotSim), Fmt("%.3f", ref.plotS),
         Fmt("%.3f", ref.penDownMm), "0"});
  t.Add({"plot --port, simulate --pty --speed 0", Fmt("%.2f", Median(servedWall)),
         Fmt("%.3f", plotS), Fmt("%.3f", penDownMm), std::to_string(differ)});
  t.Add({"the link's own cost: " + std::to_string(link.holds) + " round trips x " +
             Fmt("%.0f us", rtt * 1e6) + " + " + std::to_string(streamed) + " lines streamed x " +
             Fmt("%.1f us", perLine * 1e6) + " + " + std::to_string(link.graceExpired) +
             " grace of 0.25 s",
         Fmt("%.2f", linkCost), "", "", ""});
  t.Add({"plot --sim + link cost", Fmt("%.2f", plotSim + linkCost), "", "", ""});
  t.Add({"the streamer and simulator alone (PlotJob in this process, no job load)",
         Fmt("%.2f", ref.wallS), "", "", ""});
  Emit(opt, "served_speed",
       "plot_a4 (" + std::to_string(job.parsed.lines.size()) +
           " lines) through the served plotter at --speed 0 against plot --sim, medians of " +
           std::to_string(opt.runs) + " runs",
       t);
}

// The device's inked points, in order, with their times.
struct InkPoint {
  double x, y, t;
  bool first;  // a pen-down polyline starts here: no ink from the point before
};
std::vector<InkPoint> InkPoints(const std::vector<sim::TracePolyline>& trace) {
  std::vector<InkPoint> out;
  for (const sim::TracePolyline& p : trace)
    for (size_t i = 0; i < p.x.size(); ++i) out.push_back({p.x[i], p.y[i], p.t[i], i == 0});
  return out;
}

// Each fault's ink: at its recovery, the last inked point before and the first
// after are placed along the reference's pen-down path; going back is ink
// twice, going on past the gap is ink left out. Segments off the reference
// are stray, charged to the fault before them.
void JudgeInk(std::vector<Fault>& faults, const std::vector<sim::TracePolyline>& trace,
              const ReferencePath& path) {
  const std::vector<InkPoint> pts = InkPoints(trace);
  std::vector<double> reached(pts.size(), -1.0);  // where on the path the ink had got to
  double hint = 0;
  size_t f = 0;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    reached[i] = hint;
    if (pts[i + 1].first) continue;
    while (f + 1 < faults.size() && faults[f + 1].virtualAt <= pts[i + 1].t) ++f;
    const double mx = 0.5 * (pts[i].x + pts[i + 1].x), my = 0.5 * (pts[i].y + pts[i + 1].y);
    const double len = std::hypot(pts[i + 1].x - pts[i].x, pts[i + 1].y - pts[i].y);
    const double at = path.Locate(mx, my, hint + 0.5 * len);
    if (at < 0) {
      if (!faults.empty() && pts[i + 1].t >= faults[0].virtualAt) faults[f].strayMm += len;
      continue;
    }
    hint = at + 0.5 * len;
  }
  if (!pts.empty()) reached.back() = hint;
  // Recoveries: where the ink went on against where it had got to.
  for (Fault& fl : faults) {
    if (fl.recoveryVirtual < 0) continue;
    auto after = std::find_if(pts.begin(), pts.end(),
                              [&](const InkPoint& p) { return p.t >= fl.recoveryVirtual; });
    if (after == pts.end() || after == pts.begin()) continue;
    const InkPoint& before = *(after - 1);
    // Near where the ink had got to: a short stroke's end can lie within the
    // tolerance of its own start, or of an earlier stroke.
    const double s0 =
        path.Locate(before.x, before.y, std::max(0.0, reached[after - 1 - pts.begin()]), 0.05);
    const double s1 = path.Locate(after->x, after->y, s0, 0.05);
    if (s0 < 0 || s1 < 0) continue;
    const double step = s1 - s0;
    if (step < -0.1) fl.doubledMm = -step;
    if (step > 0.1) fl.skippedMm = step;
  }
}

// PENRELIEF_FAULT_KINDS="kill,drop": only those kinds, in turn (all when unset).
std::vector<Kind> KindsToRun() {
  static const char* kShort[] = {"kill", "noise-in", "noise-out", "drop",
                                 "hold", "override", "reset"};
  std::vector<Kind> kinds;
  const char* env = std::getenv("PENRELIEF_FAULT_KINDS");
  std::stringstream list(env ? env : "");
  for (std::string name; std::getline(list, name, ',');) {
    const auto at = std::find(std::begin(kShort), std::end(kShort), name);
    if (at == std::end(kShort))
      ThrowUsage("PENRELIEF_FAULT_KINDS: unknown kind '" + name +
                 "' (kill, noise-in, noise-out, drop, hold, override, reset)");
    kinds.push_back(static_cast<Kind>(at - std::begin(kShort)));
  }
  if (kinds.empty())
    for (int k = 0; k < kKinds; ++k) kinds.push_back(static_cast<Kind>(k));
  return kinds;
}

// Where a resume started, from its --verbose log: "resume at line N from (x, y)[, mid-line]".
void NoteResumeStart(const std::string& said, const Job& job, Fault& f) {
  const size_t at = said.find("resume at line ");
  if (at == std::string::npos) return;
  int fileLine = 0;
  if (std::sscanf(said.c_str() + at, "resume at line %d from (%lf, %lf)", &fileLine, &f.resumeX,
                  &f.resumeY) != 3)
    return;
  const auto line = std::find_if(job.parsed.lines.begin(), job.parsed.lines.end(),
                                 [&](const drivers::JobLine& l) { return l.fileLine >= fileLine; });
  f.resumeFrom = line - job.parsed.lines.begin();
  f.resumeMid = said.compare(said.find(')', at) + 1, 10, ", mid-line") == 0;
}

// The reference's pen-down length up to where a resume started.
double ReferencePenDownAt(const Job& job, const std::vector<double>& cum, const Fault& f) {
  const size_t i = static_cast<size_t>(f.resumeFrom);
  double mm = cum[i];
  if (f.resumeMid && i < job.parsed.lines.size() && job.parsed.lines[i].penDownMm > 0) {
    const drivers::JobState s = drivers::StateBefore(job.parsed, f.resumeFrom);
    mm += std::hypot(f.resumeX - s.x, f.resumeY - s.y) * cum.back() / job.parsed.penDownMm;
  }
  return mm;
}

// Each stop's pen-down excess: the device's pen-down length at rest before the
// resume against the reference's up to where the resume starts, less the
// excess already counted at the stop before; what the last resume added comes back.
// The device counts its steps' path, 0.05 % longer than the G-code's lines:
// the job's per-line lengths are scaled to the reference's total.
double PenDownExcess(std::vector<Fault>& faults, const Job& job, double finalPenDownMm,
                     double refPenDownMm) {
  const double scale = job.parsed.penDownMm > 0 ? refPenDownMm / job.parsed.penDownMm : 1.0;
  std::vector<double> cum(job.parsed.lines.size() + 1, 0.0);
  for (size_t i = 0; i < job.parsed.lines.size(); ++i)
    cum[i + 1] = cum[i] + scale * job.parsed.lines[i].penDownMm;
  double counted = 0;
  for (Fault& f : faults) {
    if (f.recoveryVirtual < 0 || f.resumeFrom < 0) continue;
    const double excess = f.penDownAtRest - ReferencePenDownAt(job, cum, f);
    f.excessMm = excess - counted;
    counted = excess;
  }
  return finalPenDownMm - refPenDownMm - counted;
}

std::string Outcome(const std::string& err) {
  const size_t at = err.find("error: ");
  if (at == std::string::npos) return err.empty() ? "finished" : err.substr(0, 60);
  std::string s = err.substr(at + 7);
  const size_t colon = s.find(": ");
  if (colon != std::string::npos) s = s.substr(colon + 2);
  const size_t cut = s.find_first_of(";\n");
  return s.substr(0, std::min<size_t>(cut, 70));
}

// What the campaign did: its faults, the job lines each plot run
// acknowledged, how many runs it took and whether the plot finished.
struct Campaign {
  std::vector<Fault> faults;
  std::vector<std::pair<int64_t, int64_t>> ackedRanges;  // [from, acked) of each plot run
  int64_t runs = 0;
  bool done = false;
};

// Faults one after another while the plot run `plot` lasts, the next when the
// device has received `nextLine` lines; returns the run's exit code.
int FaultsWhileRunning(Bench& served, pid_t plot, std::mt19937& rng, int64_t spacing,
                       int64_t& nextLine, const std::vector<Kind>& kinds,
                       std::vector<Fault>& faults) {
  for (;;) {
    Fault fl;
    fl.kind = kinds[faults.size() % kinds.size()];
    fl.atLine = nextLine;
    served.Arm(fl.kind, fl.atLine, static_cast<uint32_t>(rng()));
    int wst = 0;
    pid_t w = 0;
    while (!served.Fired() && (w = waitpid(plot, &wst, WNOHANG)) == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (w == plot) {
      served.Arm(kKill, -1, 0);
      return ExitCode(wst);
    }
    fl.virtualAt = served.VirtualNow();
    nextLine = served.Lines() + spacing / 2 + static_cast<int64_t>(rng() % spacing);
    if (fl.kind == kKill) kill(plot, SIGKILL);
    faults.push_back(fl);
    // A fault that stops the plot shows within a few seconds of wall time.
    for (int i = 0;
         i < 4000 && (w = waitpid(plot, &wst, WNOHANG)) == 0 && served.Lines() < nextLine; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (w == plot) return ExitCode(wst);
    faults.back().outcome = "plot went on";
  }
}

// After a run that stopped (`said` its stderr, `rec` its journal): the device
// at rest, the last fault's outcome, and the next run's arguments as a user
// would resume: --resume, or --from-line N where plot asks for it, after
// checking that the plain resume is refused.
std::vector<std::string> ResumeAfterStop(Bench& served, const Job& job, const std::string& link,
                                         const std::string& err, int status,
                                         const std::string& said,
                                         const std::optional<drivers::JournalRecord>& rec,
                                         std::vector<Fault>& faults) {
  // The device comes to rest (a killed sender's last lines run out).
  for (int i = 0; i < 5000 && !served.Resting(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  Fault* last = faults.empty() ? nullptr : &faults.back();
  if (last) {
    last->outcome = status == 137 ? "SIGKILL" : Outcome(said);
    last->acked = rec ? rec->acked : 0;
  }
  std::vector<std::string> args = {"plot", job.path, "--port", link, "--resume", "--verbose"};
  const size_t fromAt = said.find("--resume --from-line ");
  if (fromAt != std::string::npos) {
    const std::string n = std::to_string(std::atoi(said.c_str() + fromAt + 21));
    const int blind = Wait(Spawn({"plot", job.path, "--port", link, "--resume"}, err + ".blind"));
    if (last)
      last->refusedBlind =
          blind != 0 && Slurp(err + ".blind").find("--from-line") != std::string::npos;
    args.insert(args.end(), {"--from-line", n});
  }
  if (last) {
    last->recoveryVirtual = served.VirtualNow();
    last->penDownAtRest = served.PenDownMm();
  }
  if (last && rec) last->resent = std::max<int64_t>(0, rec->sent - rec->done);
  return args;
}

// The seeded campaign on the served plotter at `link`: plot runs, each
// resumed after its stop, until one finishes (at most 1000 runs).
Campaign RunCampaign(Bench& served, const Job& job, const std::string& link,
                     const std::string& journal, const std::string& dir) {
  const int64_t total = static_cast<int64_t>(job.parsed.lines.size());
  std::mt19937 rng(25);
  Campaign c;
  std::vector<std::string> args = {"plot", job.path, "--port", link};
  int64_t lastFrom = 0;
  const int64_t spacing = std::max<int64_t>(200, total / 125);  // ~115 faults: at least 100
  int64_t nextLine = spacing / 2;  // device lines received when the next fault comes
  const std::vector<Kind> kinds = KindsToRun();
  int resumed = -1;  // the fault the current run resumes after
  while (!c.done && c.runs < 1000) {
    ++c.runs;
    const std::string err = dir + "/run" + std::to_string(c.runs) + ".err";
    const pid_t plot = Spawn(args, err);
    const int status = FaultsWhileRunning(served, plot, rng, spacing, nextLine, kinds, c.faults);
    std::optional<drivers::JournalRecord> rec = drivers::ReadJournal(journal);
    const std::string said = Slurp(err);
    if (resumed >= 0) NoteResumeStart(said, job, c.faults[static_cast<size_t>(resumed)]);
    if (rec) c.ackedRanges.push_back({lastFrom, rec->acked});
    if (status == 0) {
      c.done = true;
      break;
    }
    args = ResumeAfterStop(served, job, link, err, status, said, rec, c.faults);
    if (!c.faults.empty()) resumed = static_cast<int>(c.faults.size()) - 1;
    // Where the resume starts, from its own log, for the lines sent again.
    lastFrom = rec ? rec->done : 0;
  }
  return c;
}

// The campaign's plot against the uninterrupted one: job lines no run
// acknowledged, and the final canvas's pixels unlike the reference's.
struct Verdict {
  int64_t lost = 0, differ = 0, inked = 0;
  double tailExcessMm = 0;  // pen-down length against the reference after the last resume
};

// Judges the campaign (and, in its faults, each fault's ink) against `ref`.
Verdict Judge(Campaign& c, const Job& job, const Reference& ref, const sim::Simulator& device,
              int64_t total) {
  Verdict v;
  // Lines never acknowledged by any run.
  std::vector<bool> acked(static_cast<size_t>(total), false);
  for (auto [from, to] : c.ackedRanges)
    for (int64_t i = std::max<int64_t>(0, from); i < std::min(to, total); ++i)
      acked[static_cast<size_t>(i)] = true;
  v.lost = std::count(acked.begin(), acked.end(), false);
  v.tailExcessMm = PenDownExcess(c.faults, job, device.Report().penDownMm, ref.penDownMm);
  ReferencePath path(ref.trace);
  JudgeInk(c.faults, device.Trace(), path);
  for (size_t i = 0; i < ref.canvas.size(); ++i) {
    v.differ += (ref.canvas[i] <= 127) != (device.Canvas()[i] <= 127);
    v.inked += ref.canvas[i] <= 127;
  }
  return v;
}

// One kind's row of the per-kind table, over the faults of that kind.
std::vector<std::string> KindRow(int k, const std::vector<Fault>& faults, bool done) {
  int n = 0, stops = 0, refused = 0, doubled = 0, skipped = 0;
  double ackedSum = 0, resent = 0, worstD = 0, worstS = 0, stray = 0, excess = 0, worstE = 0;
  for (const Fault& f : faults) {
    if (f.kind != k) continue;
    ++n;
    if (f.recoveryVirtual >= 0) {
      ++stops;
      ackedSum += static_cast<double>(f.acked);
      resent += static_cast<double>(f.resent);
    }
    refused += f.refusedBlind;
    doubled += f.doubledMm > 0.1;
    skipped += f.skippedMm > 0.1;
    worstD = std::max(worstD, f.doubledMm);
    worstS = std::max(worstS, f.skippedMm);
    stray += f.strayMm;
    excess += f.excessMm;
    if (std::fabs(f.excessMm) > std::fabs(worstE)) worstE = f.excessMm;
  }
  return {kKindNames[k],
          std::to_string(n),
          done ? std::to_string(n) : "?",
          std::to_string(stops),
          k == kReset ? std::to_string(refused) : "",
          stops ? Fmt("%.0f", ackedSum / stops) : "",
          stops ? Fmt("%.1f", resent / stops) : "",
          std::to_string(doubled),
          std::to_string(skipped),
          Fmt("%.3f", worstD),
          Fmt("%.3f", worstS),
          Fmt("%.3f", stray),
          Fmt("%+.3f", excess),
          Fmt("%+.3f", worstE)};
}

// The "faults" table: each kind's faults, stops and ink, under the campaign's summary.
void EmitPerKind(const Options& opt, const Campaign& c, const Verdict& v, const Reference& ref,
                 const sim::Simulator& device, int64_t total) {
  Table per({"kind", "faults", "recovered", "stopped the plot", "blind resume refused",
             "lines acked at the stops (mean)", "lines in doubt, sent and not known done (mean)",
             "strokes doubled", "strokes skipped", "doubled mm (worst)", "skipped mm (worst)",
             "stray ink mm", "pen-down excess mm (sum)", "pen-down excess mm (worst)"});
  for (int k = 0; k < kKinds; ++k) per.Add(KindRow(k, c.faults, c.done));
  Emit(opt, "faults",
       std::to_string(c.faults.size()) + " seeded faults over plot_a4 (" + std::to_string(total) +
           " lines) on a persistent served plotter, " + std::to_string(c.runs) +
           " plot runs; finished: " + (c.done ? "yes" : "no") +
           "; lines never acknowledged: " + std::to_string(v.lost) + "; pen-down length " +
           Fmt("%+.3f mm", device.Report().penDownMm - ref.penDownMm) +
           " against the uninterrupted run (" + Fmt("%+.3f mm", v.tailExcessMm) +
           " after the last resume); final canvas: " + std::to_string(v.differ) + " of " +
           std::to_string(ref.canvas.size()) + " pixels (" + std::to_string(v.inked) +
           " inked) unlike it",
       per);
}

// The "faults_each" table: every fault, where it came and what it did.
void EmitEachFault(const Options& opt, const Job& job, const std::vector<Fault>& faults) {
  Table each({"#", "kind", "at device line", "what happened", "acked", "in doubt", "doubled mm",
              "skipped mm", "stray mm", "resumed at line", "pen-down excess mm"});
  const int64_t total = static_cast<int64_t>(job.parsed.lines.size());
  for (size_t i = 0; i < faults.size(); ++i) {
    const Fault& f = faults[i];
    const std::string resumedAt =
        f.resumeFrom >= 0
            ? std::to_string(
                  job.parsed.lines[static_cast<size_t>(std::min<int64_t>(f.resumeFrom, total - 1))]
                      .fileLine) +
                  (f.resumeMid ? " (mid)" : "")
            : "";
    each.Add({std::to_string(i + 1), kKindNames[f.kind], std::to_string(f.atLine), f.outcome,
              f.recoveryVirtual >= 0 ? std::to_string(f.acked) : "",
              f.recoveryVirtual >= 0 ? std::to_string(f.resent) : "", Fmt("%.3f", f.doubledMm),
              Fmt("%.3f", f.skippedMm), Fmt("%.3f", f.strayMm), resumedAt,
              f.resumeFrom >= 0 ? Fmt("%+.3f", f.excessMm) : ""});
  }
  Emit(opt, "faults_each", "Each fault", each);
}

}  // namespace

void BenchFaults(const Options& opt) {
  const std::string dir = opt.scratch + "/faults";  // removed with the bench's scratch folder
  std::filesystem::create_directories(dir);
  const machine::MachineProfile m = machine::LoadMachine(machine::DefaultMachinePath());
  const Job job = MakePlotA4(dir, m);
  const Reference ref = InProcess(job, m);
  Speed(opt, job, m, ref, dir);

  const int64_t total = static_cast<int64_t>(job.parsed.lines.size());
  const std::string link = dir + "/plotter", journal = drivers::JournalPathFor(job.path);
  std::remove(journal.c_str());
  Bench served(m, link);
  served.Start();
  Campaign c = RunCampaign(served, job, link, journal, dir);
  served.Stop();
  const sim::Simulator& device = served.Device();
  const Verdict v = Judge(c, job, ref, device, total);
  EmitPerKind(opt, c, v, ref, device, total);
  EmitEachFault(opt, job, c.faults);
}

}  // namespace penrelief::bench
