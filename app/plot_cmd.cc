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

int RunPlot(const std::vector<std::string>& args) {
  const CommandSpec spec = PlotSpec();
  ParsedArgs a = ParseArgs(spec, args);
  const WindowFlags windowFlags = ReadWindowFlags(a, "plot");
  const std::string jobPath = a.positional[0];
  std::optional<std::string> port = a.Value("--port"), png = a.Value("--png"),
                             report = a.Value("--report");
  bool sim = a.Flag("--sim"), verbose = a.Flag("--verbose");
  if (sim == port.has_value())
    ThrowUsage("plot: give either --port DEVICE or --sim; usage: " + std::string(kPlotUsage));
  if (!sim && (png || report))
    ThrowUsage("plot: --png and --report go with --sim; usage: " + std::string(kPlotUsage));
  if (sim && a.Value("--baud")) ThrowUsage("plot: --baud goes with --port");
  if (sim && a.Flag("--resume"))
    ThrowUsage("plot: --resume needs --port: the in-process simulator starts with blank paper");
  int fromLine = 0;
  if (auto v = a.Value("--from-line")) {
    if (!a.Flag("--resume")) ThrowUsage("plot: --from-line goes with --resume");
    fromLine = ParsePositive("--from-line", *v);
  }
  if (windowFlags.preview && sim)
    ThrowUsage("plot: --preview goes with --port (it previews on the simulator, then plots there)");
  if (png) CheckOutputPath(*png, "the ink image");
  if (report) CheckOutputPath(*report, "the report");

  machine::MachineProfile machine =
      machine::LoadMachine(a.Value("--machine").value_or(machine::DefaultMachinePath()));
  // The whole file is checked, and pre-flown, before a byte is sent.
  const drivers::JobCheck check =
      a.Flag("--no-preflight") ? drivers::JobCheck() : drivers::PreflightFor(machine);
  const std::optional<std::string> onePen = a.Value("--pen");
  std::string jobText = ReadFile(jobPath);
  drivers::GcodeJob job = drivers::ParseJob(jobText, jobPath, machine, check);
  if (onePen) {
    // One pen's part alone: a job of its own, with its own journal.
    job = drivers::ParseJob(drivers::PenPartText(jobText, job, *onePen),
                            jobPath + " (pen '" + *onePen + "')", machine, check);
  }
  auto say = [&](const std::string& s) {
    if (verbose) std::fprintf(stderr, "penrelief: plot: %s\n", s.c_str());
  };
  say(std::to_string(job.lines.size()) + " lines, estimated " + FormatClock(job.seconds) +
      ", pen down " + std::to_string(static_cast<int>(job.penDownMm)) + " mm");

  std::unique_ptr<viewer::PlotWindow> window = OpenWindowIfAsked(windowFlags, machine, job, 0.0);
  if (windowFlags.preview) {
    if (!PreviewAndAsk(*window, machine, job, *port)) {
      std::fprintf(stderr, "penrelief: plot: %s was not sent to %s\n", jobPath.c_str(),
                   port->c_str());
      return 0;
    }
    if (!windowFlags.window) window.reset();
  }

  std::unique_ptr<sim::Simulator> device;
  std::unique_ptr<drivers::Transport> link;
  sim::SimConfig simConfig;
  if (sim) {
    simConfig = sim::ConfigFromMachine(machine);
    device = std::make_unique<sim::Simulator>(simConfig);
    link = drivers::OpenSimulator(*device);
  } else {
    drivers::BackendChoice choice = drivers::ChooseBackend(*port);
    say("backend for " + *port + ": " + choice.reason);
    int baud = a.Value("--baud") ? ParsePositive("--baud", *a.Value("--baud")) : machine.baud;
    link = drivers::OpenPort(choice, baud);
  }

  std::unique_ptr<drivers::Transport> paced =
      window && sim ? window->WatchSimulator(*device, *link) : nullptr;
  if (window && !sim) window->FollowDevice(job);
  drivers::PlotOptions opt;
  opt.machine = machine;
  opt.device = sim ? "simulator" : *port;
  opt.stream.rxBufferBytes = machine.rxBufferBytes;
  opt.stream.sendAndWait = a.Flag("--send-and-wait");
  opt.resume = a.Flag("--resume");
  opt.fromFileLine = fromLine;
  if (!sim)
    opt.journalPath = drivers::JournalPathFor(onePen ? jobPath + ".pen-" + *onePen : jobPath);
  if (verbose) opt.log = say;
  ProgressBar bar;
  bool tty = isatty(STDERR_FILENO) && !verbose;
  drivers::PlotProgress lastProgress;
  if (tty)
    opt.onProgress = [&](const drivers::PlotProgress& p) {
      lastProgress = p;
      bar.Show(p);
    };
  opt.interrupted = [] { return gInterrupted != 0; };
  // SIGTERM ends the plot as a Ctrl-C that is not asked: hold, pen up, journal kept.
  opt.terminated = [] { return gTerminated != 0; };
  opt.askResume = [&] {
    gInterrupted = 0;
    bar.End();
    return isatty(STDIN_FILENO) && AskResume();
  };
  // Pens: the simulator inks with the pen the plot asks for, as a person would insert it.
  HookPauses(opt, job, window.get(), device.get(), [&bar] { bar.End(); });
  if (!job.parts.empty()) {
    const machine::Pen& first = drivers::PenAt(job, 0)->pen;
    std::fprintf(stderr, "penrelief: plot: %zu pen%s, %zu change%s; pen '%s' (%s mm, %s) first\n",
                 job.parts.size(), job.parts.size() == 1 ? "" : "s", job.parts.size() - 1,
                 job.parts.size() == 2 ? "" : "s", first.name.c_str(),
                 FormatNumber(first.widthMm).c_str(), HexColor(first.color).c_str());
    const drivers::PauseRequest q{drivers::PenPrompt(first), &job.parts[0].pen, 0};
    if (onePen && !opt.resume && !(window ? window->Ask(q.prompt, nullptr) : AskAtPause(q)))
      return 130;
  }
  auto previous = std::signal(SIGINT, OnInterrupt);
  auto previousTerm = std::signal(SIGTERM, OnTerminate);
  drivers::PlotResult r;
  if (window) window->Hook(opt);
  drivers::Transport& plotLink = paced ? *paced : *link;
  try {
    r = window ? window->Run([&] { return drivers::PlotJob(plotLink, job, opt); })
               : drivers::PlotJob(plotLink, job, opt);
  } catch (...) {
    std::signal(SIGINT, previous);
    std::signal(SIGTERM, previousTerm);
    bar.End();
    throw;
  }
  std::signal(SIGINT, previous);
  std::signal(SIGTERM, previousTerm);
  if (tty && r.stream.stop == drivers::StopKind::Finished) {
    lastProgress.fraction = 1;
    lastProgress.linesAcked = lastProgress.linesTotal;
    lastProgress.penDownMm = lastProgress.penDownTotalMm;
    lastProgress.etaS = 0;
    bar.Show(lastProgress, true);
  }
  bar.End();
  link->Close();

  const drivers::StreamResult& s = r.stream;
  double seconds = s.endTime - s.startTime;
  if (sim) sim::WriteOutputs(*device, simConfig, png, std::nullopt, report);
  if (s.stop == drivers::StopKind::Finished) {
    std::printf(
        "plotted %s: %lld lines in %s (%s clock), pen down %.0f mm, %s, receive buffer %d "
        "bytes\n",
        jobPath.c_str(), static_cast<long long>(job.lines.size()), FormatClock(seconds).c_str(),
        sim ? "virtual" : "wall", job.penDownMm,
        opt.stream.sendAndWait ? "send-and-wait" : "character counting", r.rxBufferBytes);
    if (sim) {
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
    return 0;
  }
  std::string where = std::to_string(r.jobAcked) + " of " + std::to_string(job.lines.size()) +
                      " lines acknowledged";
  std::string how =
      sim ? "" : "; `penrelief plot " + jobPath + " --port " + *port + " --resume` continues";
  if (r.positionLost && !sim) how = "; " + drivers::LostPositionAdvice(job, *port, r.fromFileLine);
  std::fprintf(stderr, "penrelief: error: %s: %s; %s%s\n", jobPath.c_str(), s.message.c_str(),
               where.c_str(), s.stop == drivers::StopKind::DeviceError ? "" : how.c_str());
  if (s.stop == drivers::StopKind::Aborted) return gTerminated ? 128 + SIGTERM : 130;
  return static_cast<int>(ErrorKind::Data);
}

}  // namespace penrelief::app
