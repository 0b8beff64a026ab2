// penrelief plot: streams a G-code job to a GRBL plotter on a serial port or
// pty, or to the in-process simulator, with progress, Ctrl-C and --resume.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "app/cli.h"
#include "app/window_flags.h"
#include "core/atomic_file.h"
#include "core/color.h"
#include "core/error.h"
#include "core/format.h"
#include "core/png_io.h"
#include "core/timer.h"
#include "drivers/gcode_job.h"
#include "drivers/journal.h"
#include "drivers/plot.h"
#include "drivers/preflight.h"
#include "drivers/transport.h"
#include "machine/profile.h"
#include "simulator/machine_config.h"
#include "simulator/outputs.h"
#include "simulator/simulator.h"

namespace penrelief::app {
namespace {

const char* kPlotUsage =
    "penrelief plot JOB.gcode (--port DEVICE [--baud N] | --sim [--png ink.png] "
    "[--report r.json]) [--machine machines/X.toml] [--pen NAME] [--resume [--from-line N]] "
    "[--send-and-wait] [--verbose] "
    "[--window [--screenshot end.png] [--exit-when-done]] [--preview (with --port)] "
    "[--no-preflight]";

volatile std::sig_atomic_t gInterrupted = 0, gTerminated = 0;
void OnInterrupt(int) {
  gInterrupted = 1;
}
void OnTerminate(int) {
  gTerminated = 1;
}

// One terminal line, redrawn at most 10 times a second.
class ProgressBar {
 public:
  void Show(const drivers::PlotProgress& p, bool force = false) {
    double now = SteadySeconds();
    if (!force && now - last_ < 0.1) return;
    last_ = now;
    const int width = 24;
    int filled = static_cast<int>(p.fraction * width + 0.5);
    std::string bar(static_cast<size_t>(filled), '#');
    bar.resize(width, '.');
    std::fprintf(stderr,
                 "\r[%s] %3.0f%%  %lld/%lld lines  pen down %.2f/%.2f m  ETA %s  %.0f lines/s ",
                 bar.c_str(), 100 * p.fraction, static_cast<long long>(p.linesAcked),
                 static_cast<long long>(p.linesTotal), p.penDownMm / 1000, p.penDownTotalMm / 1000,
                 FormatClock(p.etaS).c_str(), p.linesPerS);
    std::fflush(stderr);
    shown_ = true;
  }
  void End() {
    if (shown_) std::fputc('\n', stderr);
    shown_ = false;
  }

 private:
  double last_ = -1;
  bool shown_ = false;
};

// Asks on the terminal whether to resume; without one the answer is abort.
bool AskResume() {
  FILE* tty = std::fopen("/dev/tty", "r+");
  if (!tty) return false;
  std::fputs("\npaused: feed hold, pen up. [r]esume or [a]bort? ", tty);
  std::fflush(tty);
  char buf[16] = {0};
  bool resume = std::fgets(buf, sizeof buf, tty) && (buf[0] == 'r' || buf[0] == 'R');
  std::fclose(tty);
  return resume;
}

// The per-pen lines of the simulator's report.
void PrintPens(const sim::SimReport& rep) {
  for (const sim::PenReport& p : rep.pens)
    std::printf("  pen '%s': pen down %.0f mm, up %.0f mm, %lld lifts, %s\n", p.name.c_str(),
                p.penDownMm, p.penUpMm, static_cast<long long>(p.penLifts),
                FormatClock(p.seconds).c_str());
}

int ParsePositive(const std::string& option, const std::string& s) {
  try {
    size_t used = 0;
    int b = std::stoi(s, &used);
    if (used == s.size() && b > 0) return b;
  } catch (const std::exception&) {
  }
  ThrowUsage("plot: " + option + " needs a positive whole number, not '" + s + "'");
}

}  // namespace

CommandSpec PlotSpec() {
  CommandSpec spec{"plot",
                   kPlotUsage,
                   1,
                   {"--port", "--baud", "--png", "--report", "--machine", "--from-line", "--pen"},
                   {"--sim", "--resume", "--send-and-wait", "--verbose", "--no-preflight"},
                   {}};
  spec.valueOptions.insert(kWindowValueOptions.begin(), kWindowValueOptions.end());
  spec.flagOptions.insert(kWindowFlagOptions.begin(), kWindowFlagOptions.end());
  spec.flagOptions.insert("--preview");
  spec.brief = "stream a job to a GRBL plotter (or the simulator); Ctrl-C pauses";
  spec.summary =
      "Stream a job to a GRBL plotter on a serial port or pty, or to the simulator; Ctrl-C "
      "pauses, --resume continues after a crash.";
  spec.Describe("--port", "the device (serial port or pty)", "", "DEVICE")
      .Describe("--baud", "the line speed", "the profile's baud", "N")
      .Describe("--sim", "plot on the in-process simulator")
      .Describe("--png", "with --sim: the inked paper", "", "OUT.png")
      .Describe("--report", "with --sim: the simulator's report (JSON)", "", "OUT.json")
      .Describe("--machine", "the machine profile", kDefaultMachineHelp, "MACHINE.toml")
      .Describe("--pen", "plot one pen's part of a job with pens alone", "", "NAME")
      .Describe("--resume", "continue an interrupted plot from its journal (with its pen)")
      .Describe(
          "--from-line",
          "with --resume: start at this line of the file, once the pen is re-zeroed (after an "
          "alarm lost the position)",
          "", "N")
      .Describe("--send-and-wait", "one line at a time instead of character counting")
      .Describe("--verbose", "log the exchange with the device")
      .Describe("--no-preflight",
                "send even when the job leaves the area, exceeds the feeds or names another "
                "profile")
      .Describe("--window", "watch the plot in a window (the simulator, or a device followed)")
      .Describe("--screenshot", "with --window: save the last frame", "", "OUT.png")
      .Describe("--exit-when-done", "with --window: close the window when the plot ends")
      .Describe("--preview", "with --port: simulate in the window first, then ask to send");
  return spec;
}

namespace {

// What plot was asked, checked: where to, which job and which of its pens.
struct PlotArgs {
  WindowFlags windowFlags;
  std::string jobPath;
  std::optional<std::string> port, png, report, baud, machine, onePen;
  bool sim = false, verbose = false, resume = false, sendAndWait = false, noPreflight = false;
  int fromLine = 0;
};

// Parses and checks the command line; a usage Error names the first thing wrong.
PlotArgs ReadPlotArgs(const std::vector<std::string>& args) {
  const CommandSpec spec = PlotSpec();
  ParsedArgs a = ParseArgs(spec, args);
  PlotArgs p;
  p.windowFlags = ReadWindowFlags(a, "plot");
  p.jobPath = a.positional[0];
  p.port = a.Value("--port"), p.png = a.Value("--png"), p.report = a.Value("--report");
  p.sim = a.Flag("--sim"), p.verbose = a.Flag("--verbose");
  if (p.sim == p.port.has_value())
    ThrowUsage("plot: give either --port DEVICE or --sim; usage: " + std::string(kPlotUsage));
  if (!p.sim && (p.png || p.report))
    ThrowUsage("plot: --png and --report go with --sim; usage: " + std::string(kPlotUsage));
  p.baud = a.Value("--baud");
  if (p.sim && p.baud) ThrowUsage("plot: --baud goes with --port");
  p.resume = a.Flag("--resume");
  if (p.sim && p.resume)
    ThrowUsage("plot: --resume needs --port: the in-process simulator starts with blank paper");
  if (auto v = a.Value("--from-line")) {
    if (!p.resume) ThrowUsage("plot: --from-line goes with --resume");
    p.fromLine = ParsePositive("--from-line", *v);
  }
  if (p.windowFlags.preview && p.sim)
    ThrowUsage("plot: --preview goes with --port (it previews on the simulator, then plots there)");
  if (p.png) CheckOutputPath(*p.png, "the ink image");
  if (p.report) CheckOutputPath(*p.report, "the report");
  p.machine = a.Value("--machine"), p.onePen = a.Value("--pen");
  p.sendAndWait = a.Flag("--send-and-wait"), p.noPreflight = a.Flag("--no-preflight");
  return p;
}

// With --verbose: one line of what plot does, on stderr.
void Say(const PlotArgs& a, const std::string& s) {
  if (a.verbose) std::fprintf(stderr, "penrelief: plot: %s\n", s.c_str());
}

// `s` as one shell word: as it is when plain, else in single quotes.
std::string ShellQuoted(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                        "0123456789._-/+:") == std::string::npos)
    return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The job, checked and pre-flown as a whole before a byte is sent; with --pen
// only that pen's part, a job of its own (with its own journal).
drivers::GcodeJob LoadPlotJob(const PlotArgs& a, const machine::MachineProfile& machine) {
  const drivers::JobCheck check =
      a.noPreflight ? drivers::JobCheck() : drivers::PreflightFor(machine);
  std::string jobText = ReadFile(a.jobPath);
  drivers::GcodeJob job = drivers::ParseJob(jobText, a.jobPath, machine, check);
  if (a.onePen) {
    job = drivers::ParseJob(drivers::PenPartText(jobText, job, *a.onePen),
                            a.jobPath + " (pen '" + *a.onePen + "')", machine, check);
  }
  job.plotArgs = ShellQuoted(a.jobPath) + (a.onePen ? " --pen " + ShellQuoted(*a.onePen) : "");
  return job;
}

// Where the plot goes: the in-process simulator (`device`) or the port.
struct PlotLink {
  std::unique_ptr<sim::Simulator> device;
  std::unique_ptr<drivers::Transport> link;
  sim::SimConfig simConfig;
};

// Opens the simulator, or the port through the backend chosen for it.
PlotLink OpenPlotLink(const PlotArgs& a, const machine::MachineProfile& machine) {
  PlotLink l;
  if (a.sim) {
    l.simConfig = sim::ConfigFromMachine(machine);
    l.device = std::make_unique<sim::Simulator>(l.simConfig);
    l.link = drivers::OpenSimulator(*l.device);
  } else {
    drivers::BackendChoice choice = drivers::ChooseBackend(*a.port);
    Say(a, "backend for " + *a.port + ": " + choice.reason);
    int baud = a.baud ? ParsePositive("--baud", *a.baud) : machine.baud;
    l.link = drivers::OpenPort(choice, baud);
  }
  return l;
}

// The progress line on a terminal (not with --verbose), and the last progress shown.
struct PlotTerminal {
  ProgressBar bar;
  bool tty = false;
  drivers::PlotProgress lastProgress;
};

// The plot's options: the stream, the resume, the journal (for a port), the
// log, and the progress line, Ctrl-C and SIGTERM on `term`.
drivers::PlotOptions PlotOptionsFor(const PlotArgs& a, const machine::MachineProfile& machine,
                                    PlotTerminal& term) {
  drivers::PlotOptions opt;
  opt.machine = machine;
  opt.device = a.sim ? "simulator" : *a.port;
  opt.stream.rxBufferBytes = machine.rxBufferBytes;
  opt.stream.sendAndWait = a.sendAndWait;
  opt.resume = a.resume;
  opt.fromFileLine = a.fromLine;
  if (!a.sim)
    opt.journalPath =
        drivers::JournalPathFor(a.onePen ? a.jobPath + ".pen-" + *a.onePen : a.jobPath);
  if (a.verbose) opt.log = [&a](const std::string& s) { Say(a, s); };
  term.tty = isatty(STDERR_FILENO) && !a.verbose;
  if (term.tty)
    opt.onProgress = [&term](const drivers::PlotProgress& p) {
      term.lastProgress = p;
      term.bar.Show(p);
    };
  opt.interrupted = [] { return gInterrupted != 0; };
  // SIGTERM ends the plot as a Ctrl-C that is not asked: hold, pen up, journal kept.
  opt.terminated = [] { return gTerminated != 0; };
  opt.askResume = [&term] {
    gInterrupted = 0;
    term.bar.End();
    return isatty(STDIN_FILENO) && AskResume();
  };
  return opt;
}

// A job with pens names them and its first; with --pen (not resuming) the
// pen is asked for first: false when the person declines.
bool FirstPenReady(const PlotArgs& a, const drivers::GcodeJob& job, const drivers::PlotOptions& opt,
                   viewer::PlotWindow* window) {
  if (job.parts.empty()) return true;
  const machine::Pen& first = drivers::PenAt(job, 0)->pen;
  std::fprintf(stderr, "penrelief: plot: %zu pen%s, %zu change%s; pen '%s' (%s mm, %s) first\n",
               job.parts.size(), job.parts.size() == 1 ? "" : "s", job.parts.size() - 1,
               job.parts.size() == 2 ? "" : "s", first.name.c_str(),
               FormatNumber(first.widthMm).c_str(), HexColor(first.color).c_str());
  if (!a.onePen || opt.resume) return true;
  const drivers::PauseRequest q{drivers::PenPrompt(first), &job.parts[0].pen, 0};
  return window ? window->Ask(q.prompt, nullptr) : AskAtPause(q);
}

// The plot itself, in the window when one is open, with Ctrl-C and SIGTERM
// caught while it runs (and the terminal's handlers put back after).
drivers::PlotResult PlotWithSignals(drivers::Transport& link, const drivers::GcodeJob& job,
                                    drivers::PlotOptions& opt, viewer::PlotWindow* window,
                                    PlotTerminal& term) {
  auto previous = std::signal(SIGINT, OnInterrupt);
  auto previousTerm = std::signal(SIGTERM, OnTerminate);
  drivers::PlotResult r;
  if (window) window->Hook(opt);
  try {
    r = window ? window->Run([&] { return drivers::PlotJob(link, job, opt); })
               : drivers::PlotJob(link, job, opt);
  } catch (...) {
    std::signal(SIGINT, previous);
    std::signal(SIGTERM, previousTerm);
    term.bar.End();
    throw;
  }
  std::signal(SIGINT, previous);
  std::signal(SIGTERM, previousTerm);
  return r;
}

// A finished plot's progress line at 100%, then the line ended.
void EndProgress(PlotTerminal& term, const drivers::PlotResult& r) {
  if (term.tty && r.stream.stop == drivers::StopKind::Finished) {
    term.lastProgress.fraction = 1;
    term.lastProgress.linesAcked = term.lastProgress.linesTotal;
    term.lastProgress.penDownMm = term.lastProgress.penDownTotalMm;
    term.lastProgress.etaS = 0;
    term.bar.Show(term.lastProgress, true);
  }
  term.bar.End();
}

// The finished plot's summary on stdout, with the simulator's figures.
void PrintPlotted(const PlotArgs& a, const drivers::GcodeJob& job, const drivers::PlotResult& r,
                  const drivers::PlotOptions& opt, sim::Simulator* device) {
  const drivers::StreamResult& s = r.stream;
  double seconds = s.endTime - s.startTime;
  std::printf(
      "plotted %s: %lld lines in %s (%s clock), pen down %.0f mm, %s, receive buffer %d "
      "bytes\n",
      a.jobPath.c_str(), static_cast<long long>(job.lines.size()), FormatClock(seconds).c_str(),
      a.sim ? "virtual" : "wall", job.penDownMm,
      opt.stream.sendAndWait ? "send-and-wait" : "character counting", r.rxBufferBytes);
  if (!a.sim) return;
  sim::SimReport rep = device->Report();
  std::printf("simulator: plot %.1f s, starved %.2f s (%.2f%%), %lld bytes lost, %lld errors\n",
              rep.plotSeconds, rep.starvationSeconds,
              rep.plotSeconds > 0 ? 100 * rep.starvationSeconds / rep.plotSeconds : 0.0,
              static_cast<long long>(rep.bytesLost), static_cast<long long>(rep.errorReplies));
  if (!rep.pens.empty())
    std::printf("simulator: %lld pen change%s\n", static_cast<long long>(rep.penChanges),
                rep.penChanges == 1 ? "" : "s");
  PrintPens(rep);
}

// A plot that stopped: one error line with how far it got and how to go on;
// returns the exit code (130, or 128 + SIGTERM, for an abort).
int ReportStop(const PlotArgs& a, const drivers::GcodeJob& job, const drivers::PlotResult& r) {
  const drivers::StreamResult& s = r.stream;
  std::string where = std::to_string(r.jobAcked) + " of " + std::to_string(job.lines.size()) +
                      " lines acknowledged";
  std::string how =
      a.sim ? "" : "; `penrelief plot " + a.jobPath + " --port " + *a.port + " --resume` continues";
  if (r.positionLost && !a.sim)
    how = "; " + drivers::LostPositionAdvice(job, *a.port, r.fromFileLine);
  std::fprintf(stderr, "penrelief: error: %s: %s; %s%s\n", a.jobPath.c_str(), s.message.c_str(),
               where.c_str(), s.stop == drivers::StopKind::DeviceError ? "" : how.c_str());
  if (s.stop == drivers::StopKind::Aborted) return gTerminated ? 128 + SIGTERM : 130;
  return static_cast<int>(ErrorKind::Data);
}

}  // namespace

int RunPlot(const std::vector<std::string>& args) {
  const PlotArgs a = ReadPlotArgs(args);
  const machine::MachineProfile machine =
      machine::LoadMachine(a.machine.value_or(machine::DefaultMachinePath()));
  const drivers::GcodeJob job = LoadPlotJob(a, machine);
  Say(a, std::to_string(job.lines.size()) + " lines, estimated " + FormatClock(job.seconds) +
             ", pen down " + std::to_string(static_cast<int>(job.penDownMm)) + " mm");

  std::unique_ptr<viewer::PlotWindow> window = OpenWindowIfAsked(a.windowFlags, machine, job, 0.0);
  if (a.windowFlags.preview) {
    if (!PreviewAndAsk(*window, machine, job, *a.port)) {
      std::fprintf(stderr, "penrelief: plot: %s was not sent to %s\n", a.jobPath.c_str(),
                   a.port->c_str());
      return 0;
    }
    if (!a.windowFlags.window) window.reset();
  }
  PlotLink l = OpenPlotLink(a, machine);
  std::unique_ptr<drivers::Transport> paced =
      window && a.sim ? window->WatchSimulator(*l.device, *l.link) : nullptr;
  if (window && !a.sim) window->FollowDevice(job);
  PlotTerminal term;
  drivers::PlotOptions opt = PlotOptionsFor(a, machine, term);
  // Pens: the simulator inks with the pen the plot asks for, as a person would insert it.
  HookPauses(opt, job, window.get(), l.device.get(), [&term] { term.bar.End(); });
  if (!FirstPenReady(a, job, opt, window.get())) return 130;
  const drivers::PlotResult r =
      PlotWithSignals(paced ? *paced : *l.link, job, opt, window.get(), term);
  EndProgress(term, r);
  l.link->Close();

  if (a.sim) sim::WriteOutputs(*l.device, l.simConfig, a.png, std::nullopt, a.report);
  if (r.stream.stop != drivers::StopKind::Finished) return ReportStop(a, job, r);
  PrintPlotted(a, job, r, opt, l.device.get());
  return 0;
}

}  // namespace penrelief::app
