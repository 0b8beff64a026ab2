// penrelief simulate: a G-code job on the virtual plotter (ink PNG, pen trace,
// report), or the virtual plotter served on a pty for any serial sender.
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "app/cli.h"
#include "app/window_flags.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/png_io.h"
#include "core/timer.h"
#include "drivers/gcode_job.h"
#include "drivers/plot.h"
#include "drivers/preflight.h"
#include "drivers/transport.h"
#include "machine/profile.h"
#include "simulator/machine_config.h"
#include "simulator/outputs.h"
#include "simulator/pty_server.h"
#include "simulator/simulator.h"

namespace penrelief::app {
namespace {

volatile std::sig_atomic_t gStop = 0, gTerminated = 0, gWriteNow = 0;
void OnSignal(int signal) {
  gStop = 1;
  if (signal == SIGTERM) gTerminated = 1;
}
void OnUser1(int) {
  gWriteNow = 1;
}

const char* kSimulateUsage =
    "penrelief simulate JOB.gcode [--machine machines/X.toml] [--png ink.png] "
    "[--trace trace.svg|trace.json] [--report report.json] [--speed F] [--no-preflight] "
    "[--window [--screenshot end.png] [--exit-when-done]] | simulate --pty [--once] "
    "[--link PATH] [--report-every S] [--reset-on-open] [--speed F] [...]";

double ParseSeconds(const std::string& option, const std::string& text) {
  double v = 0;
  try {
    size_t used = 0;
    v = std::stod(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    ThrowUsage("simulate: " + option + " needs a number, not '" + text + "'");
  }
  if (!(v >= 0) || v > 1e9) ThrowUsage("simulate: " + option + " must be 0 or more seconds");
  return v;
}

// The plotter served on a pty until SIGINT or SIGTERM (or, with --once, until
// its client closes the port); the outputs are written on SIGUSR1, every
// --report-every seconds and at the end.
int ServeOnPty(const ParsedArgs& parsed, sim::Simulator& sim, const sim::SimConfig& config,
               double speed, const std::optional<std::string>& png,
               const std::optional<std::string>& trace, const std::optional<std::string>& report) {
  sim::PtyServer server;
  std::string error;
  if (!server.Open(&error, parsed.Value("--link").value_or(""))) ThrowData("simulate: " + error);
  std::printf("%s\n", server.DevicePath().c_str());
  std::fflush(stdout);
  std::signal(SIGUSR1, OnUser1);
  const double every = parsed.Value("--report-every")
                           ? ParseSeconds("--report-every", *parsed.Value("--report-every"))
                           : 0;
  double lastWrite = SteadySeconds();
  auto write = [&] { sim::WriteOutputs(sim, config, png, trace, report, &server.Stats()); };
  sim::ServeOptions opt;
  opt.speed = speed;
  opt.once = parsed.Flag("--once");
  opt.resetOnOpen = parsed.Flag("--reset-on-open");
  opt.stop = &gStop;
  opt.onTurn = [&] {
    const bool due = every > 0 && SteadySeconds() - lastWrite >= every;
    if (!gWriteNow && !due) return;
    gWriteNow = 0;
    lastWrite = SteadySeconds();
    write();
  };
  server.Serve(sim, opt);
  write();
  return 0;
}

}  // namespace

CommandSpec SimulateSpec() {
  CommandSpec spec{
      "simulate",
      kSimulateUsage,
      1,
      {"--machine", "--png", "--trace", "--report", "--speed", "--link", "--report-every"},
      {"--pty", "--no-preflight", "--once", "--reset-on-open"},
      {}};
  spec.valueOptions.insert(kWindowValueOptions.begin(), kWindowValueOptions.end());
  spec.flagOptions.insert(kWindowFlagOptions.begin(), kWindowFlagOptions.end());
  spec.brief = "run a job on the virtual GRBL plotter, or serve it on a pty";
  spec.summary =
      "Run a job on the virtual GRBL plotter (ink PNG, pen trace, report), or serve the virtual "
      "plotter on a pty (--pty prints the device path).";
  spec.Describe("--machine", "the machine profile", kDefaultMachineHelp, "MACHINE.toml")
      .Describe("--png", "the inked paper (10 px/mm)", "", "OUT.png")
      .Describe("--trace", "the pen trace, SVG or JSON by extension", "", "OUT.svg|OUT.json")
      .Describe("--report", "plot time, distances, lifts, errors (JSON)", "", "OUT.json")
      .Describe("--speed",
                "times real time; 0 runs as fast as possible (with --pty: event to event, as fast "
                "as the link allows)",
                "0 (1 with --pty)", "F")
      .Describe("--pty",
                "serve the plotter on a pseudo-terminal instead of running a job; it stays on "
                "across clients, its state, position and paper kept")
      .Describe("--once", "with --pty: serve one client (its opening resets the board), then end")
      .Describe("--link", "with --pty: a symbolic link to the device at this path", "", "PATH")
      .Describe("--report-every",
                "with --pty: write the outputs this often (and on SIGUSR1, and at the end)", "",
                "SECONDS")
      .Describe("--reset-on-open", "with --pty: a client's opening resets the board (DTR)")
      .Describe("--no-preflight",
                "run even when the job leaves the area, exceeds the feeds or names another "
                "profile")
      .Describe("--window", "watch the plot in a window; keys 1-4 set the speed, space holds")
      .Describe("--screenshot", "with --window: save the last frame", "", "OUT.png")
      .Describe("--exit-when-done", "with --window: close the window when the plot ends");
  return spec;
}

int RunSimulate(const std::vector<std::string>& args) {
  bool pty = false;
  for (const std::string& a : args) pty = pty || a == "--pty";
  CommandSpec spec = SimulateSpec();
  if (pty) spec.positional = 0;  // the pty serves; there is no job
  ParsedArgs parsed = ParseArgs(spec, args);
  const WindowFlags windowFlags = ReadWindowFlags(parsed, "simulate");
  if (pty && windowFlags.window)
    ThrowUsage("simulate: --window goes with a job; a --pty client plots with `plot --window`");
  for (const char* o : {"--link", "--report-every"})
    if (!pty && parsed.Value(o)) ThrowUsage(std::string("simulate: ") + o + " goes with --pty");
  for (const char* o : {"--once", "--reset-on-open"})
    if (!pty && parsed.Flag(o)) ThrowUsage(std::string("simulate: ") + o + " goes with --pty");
  std::optional<std::string> png = parsed.Value("--png"), trace = parsed.Value("--trace"),
                             report = parsed.Value("--report");
  if (png) CheckOutputPath(*png, "the ink image");
  if (trace) CheckOutputPath(*trace, "the pen trace");
  if (report) CheckOutputPath(*report, "the report");
  double speed = pty ? 1.0 : 0.0;
  if (auto s = parsed.Value("--speed")) {
    try {
      speed = std::stod(*s);
    } catch (const std::exception&) {
      ThrowUsage("simulate: --speed needs a number, not '" + *s + "'");
    }
    if (!(speed >= 0)) ThrowUsage("simulate: --speed must be 0 (as fast as possible) or more");
  }
  machine::MachineProfile machine =
      machine::LoadMachine(parsed.Value("--machine").value_or(machine::DefaultMachinePath()));
  sim::SimConfig config = sim::ConfigFromMachine(machine);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  sim::Simulator sim(config);

  if (pty) return ServeOnPty(parsed, sim, config, speed, png, trace, report);

  // The same streaming code a real plot uses, on the simulator's clock (paced
  // to wall time by --speed); a machine with limit switches is homed first.
  const std::string& jobPath = parsed.positional[0];
  drivers::GcodeJob job = drivers::LoadJob(
      jobPath, machine,
      parsed.Flag("--no-preflight") ? drivers::JobCheck() : drivers::PreflightFor(machine));
  std::unique_ptr<viewer::PlotWindow> window = OpenWindowIfAsked(windowFlags, machine, job, speed);
  std::unique_ptr<drivers::Transport> raw =
      drivers::OpenSimulator(sim, 0.0005, window ? 0.0 : speed);
  std::unique_ptr<drivers::Transport> paced = window ? window->WatchSimulator(sim, *raw) : nullptr;
  drivers::Transport& link = paced ? *paced : *raw;
  drivers::PlotOptions opt;
  opt.machine = machine;
  opt.device = "simulator";
  opt.stream.rxBufferBytes = machine.rxBufferBytes;
  opt.interrupted = [] { return gStop != 0; };
  opt.terminated = [] { return gTerminated != 0; };
  HookPauses(opt, job, window.get(), &sim);
  if (window) window->Hook(opt);
  drivers::PlotResult result = window
                                   ? window->Run([&] { return drivers::PlotJob(link, job, opt); })
                                   : drivers::PlotJob(link, job, opt);
  link.Close();
  if (result.stream.stop != drivers::StopKind::Finished)
    std::fprintf(stderr, "penrelief: simulate: %s: %s\n", jobPath.c_str(),
                 result.stream.message.c_str());
  sim::WriteOutputs(sim, config, png, trace, report);
  sim::SimReport r = sim.Report();
  std::printf(
      "plot %.1f s, pen down %.1f mm, pen up %.1f mm, %lld lifts, %lld lines, %lld errors, "
      "%lld bytes lost, starved %.2f s; of the plot, %.1f s G4 dwell and %.1f s $1 stop delay\n",
      r.plotSeconds, r.penDownMm, r.penUpMm, static_cast<long long>(r.penLifts),
      static_cast<long long>(r.linesReceived), static_cast<long long>(r.errorReplies),
      static_cast<long long>(r.bytesLost), r.starvationSeconds, r.dwellSeconds, r.stopDelaySeconds);
  for (const sim::PenReport& p : r.pens)
    std::printf("  pen '%s': pen down %.1f mm, up %.1f mm, %lld lifts, %.1f s\n", p.name.c_str(),
                p.penDownMm, p.penUpMm, static_cast<long long>(p.penLifts), p.seconds);
  if (result.stream.stop == drivers::StopKind::Aborted) return gTerminated ? 128 + SIGTERM : 130;
  return result.stream.stop != drivers::StopKind::Finished || r.errorReplies > 0 || r.alarms > 0
             ? 1
             : 0;
}

}  // namespace penrelief::app
