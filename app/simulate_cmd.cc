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

volatile std::sig_atomic_t gStop = 0, gTerminated = 0;
void OnSignal(int signal) {
  gStop = 1;
  if (signal == SIGTERM) gTerminated = 1;
}

const char* kSimulateUsage =
    "penrelief simulate JOB.gcode [--machine machines/X.toml] [--png ink.png] "
    "[--trace trace.svg|trace.json] [--report report.json] [--speed F] [--no-preflight] "
    "[--window [--screenshot end.png] [--exit-when-done]] | simulate --pty [...]";

}  // namespace

int RunSimulate(const std::vector<std::string>& args) {
  bool pty = false;
  for (const std::string& a : args) pty = pty || a == "--pty";
  CommandSpec spec{"simulate",
                   kSimulateUsage,
                   pty ? 0u : 1u,
                   {"--machine", "--png", "--trace", "--report", "--speed"},
                   {"--pty", "--no-preflight"},
                   {}};
  spec.valueOptions.insert(kWindowValueOptions.begin(), kWindowValueOptions.end());
  spec.flagOptions.insert(kWindowFlagOptions.begin(), kWindowFlagOptions.end());
  spec.summary =
      "Run a job on the virtual GRBL plotter (ink PNG, pen trace, report), or serve the virtual "
      "plotter on a pty (--pty prints the device path).";
  spec.Describe("--machine", "the machine profile", "machines/grbl_servo_a4.toml", "PATH")
      .Describe("--png", "the inked paper (10 px/mm)", "", "PATH")
      .Describe("--trace", "the pen trace, SVG or JSON by extension", "", "PATH")
      .Describe("--report", "plot time, distances, lifts, errors (JSON)", "", "PATH")
      .Describe("--speed", "times real time; 0 runs as fast as possible", "0 (1 with --pty)", "F")
      .Describe("--pty", "serve the plotter on a pseudo-terminal instead of running a job")
      .Describe("--no-preflight",
                "run even when the job leaves the area, exceeds the feeds or names another "
                "profile")
      .Describe("--window", "watch the plot in a window; keys 1-4 set the speed, space holds")
      .Describe("--screenshot", "with --window: save the last frame", "", "PATH")
      .Describe("--exit-when-done", "with --window: close the window when the plot ends");
  ParsedArgs parsed = ParseArgs(spec, args);
  const WindowFlags windowFlags = ReadWindowFlags(parsed, "simulate");
  if (pty && windowFlags.window)
    ThrowUsage("simulate: --window goes with a job; a --pty client plots with `plot --window`");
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

  if (pty) {
    sim::PtyServer server;
    std::string error;
    if (!server.Open(&error)) ThrowData("simulate: " + error);
    std::printf("%s\n", server.DevicePath().c_str());
    std::fflush(stdout);
    server.Serve(sim, speed, &gStop);
    sim::WriteOutputs(sim, config, png, trace, report);
    return 0;
  }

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
