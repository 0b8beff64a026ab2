// penrelief simulate: a G-code job on the virtual plotter (ink PNG, pen trace,
// report), or the virtual plotter served on a pty for any serial sender.
#include <time.h>

#include <csignal>
#include <cstdio>
#include <deque>
#include <optional>
#include <string>

#include "app/cli.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/machine.h"
#include "core/png_io.h"
#include "simulator/machine_config.h"
#include "simulator/outputs.h"
#include "simulator/pty_server.h"
#include "simulator/simulator.h"

namespace penrelief {
namespace {

volatile std::sig_atomic_t gStop = 0;
void OnSignal(int) {
  gStop = 1;
}

const char* kSimulateUsage =
    "penrelief simulate JOB.gcode [--machine machines/X.toml] [--png ink.png] "
    "[--trace trace.svg|trace.json] [--report report.json] [--speed F] | simulate --pty [...]";

void SleepSeconds(double s) {
  if (s <= 0) return;
  timespec ts{static_cast<time_t>(s),
              static_cast<long>((s - static_cast<double>(static_cast<time_t>(s))) * 1e9)};
  nanosleep(&ts, nullptr);
}

// GRBL's character-counting stream over the in-process link: at most the
// receive buffer's size unacknowledged. Stand-in for drivers/' streamer.
void StreamJob(sim::Simulator& sim, const std::string& job, int rxBytes, double speed) {
  std::deque<size_t> inFlight;
  size_t pos = 0, used = 0;
  std::string pending;
  uint8_t buf[512];
  const double step = 0.002;
  while ((pos < job.size() || !inFlight.empty()) && sim.LinkUp() && !gStop) {
    while (pos < job.size()) {
      size_t end = job.find('\n', pos);
      end = end == std::string::npos ? job.size() : end + 1;
      std::string line = job.substr(pos, end - pos);
      if (line.back() != '\n') line += '\n';
      if (used + line.size() > static_cast<size_t>(rxBytes) && !inFlight.empty()) break;
      sim.HostWrite(reinterpret_cast<const uint8_t*>(line.data()), line.size());
      used += line.size();
      inFlight.push_back(line.size());
      pos = end;
    }
    sim.Advance(step);
    if (speed > 0) SleepSeconds(step / speed);
    size_t n;
    while ((n = sim.HostRead(buf, sizeof buf)) > 0) pending.append(reinterpret_cast<char*>(buf), n);
    size_t eol;
    while ((eol = pending.find('\n')) != std::string::npos) {
      std::string reply = pending.substr(0, eol);
      pending.erase(0, eol + 1);
      if (!reply.empty() && reply.back() == '\r') reply.pop_back();
      if (reply == "ok" || reply.rfind("error:", 0) == 0) {
        if (reply != "ok") std::fprintf(stderr, "penrelief: simulate: %s\n", reply.c_str());
        if (!inFlight.empty()) {
          used -= inFlight.front();
          inFlight.pop_front();
        }
      } else if (reply.rfind("ALARM:", 0) == 0) {
        std::fprintf(stderr, "penrelief: simulate: %s\n", reply.c_str());
        return;
      }
    }
  }
  sim.Advance(1.0);  // the machine settles after the last reply
}

void WriteOutputs(const sim::Simulator& sim, const sim::SimConfig& config,
                  const std::optional<std::string>& png, const std::optional<std::string>& trace,
                  const std::optional<std::string>& report) {
  if (png) WriteFileAtomic(*png, EncodePng(sim::CanvasImage(sim)));
  if (trace) {
    bool json = trace->size() >= 5 && trace->substr(trace->size() - 5) == ".json";
    WriteFileAtomic(*trace, json ? sim::TraceJson(sim) : sim::TraceSvg(sim, config));
  }
  if (report) WriteFileAtomic(*report, sim::ReportJson(sim.Report()));
}

}  // namespace

int RunSimulate(const std::vector<std::string>& args) {
  bool pty = false;
  for (const std::string& a : args) pty = pty || a == "--pty";
  CommandSpec spec{"simulate",    kSimulateUsage,
                   pty ? 0u : 1u, {"--machine", "--png", "--trace", "--report", "--speed"},
                   {"--pty"},     {}};
  ParsedArgs parsed = ParseArgs(spec, args);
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
  MachineProfile machine = LoadMachine(parsed.Value("--machine").value_or(DefaultMachinePath()));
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
    WriteOutputs(sim, config, png, trace, report);
    return 0;
  }

  std::string job = ReadFile(parsed.positional[0]);
  // A machine with limit switches starts in alarm until homed, as GRBL does.
  if (machine.homing) job = "$H\n" + job;
  StreamJob(sim, job, config.rxBufferBytes, speed);
  WriteOutputs(sim, config, png, trace, report);
  sim::SimReport r = sim.Report();
  std::printf(
      "plot %.1f s, pen down %.1f mm, pen up %.1f mm, %lld lifts, %lld lines, %lld errors, "
      "%lld bytes lost, starved %.2f s\n",
      r.plotSeconds, r.penDownMm, r.penUpMm, static_cast<long long>(r.penLifts),
      static_cast<long long>(r.linesReceived), static_cast<long long>(r.errorReplies),
      static_cast<long long>(r.bytesLost), r.starvationSeconds);
  if (gStop) return 130;
  return r.errorReplies > 0 || r.alarms > 0 || !sim.LinkUp() ? 1 : 0;
}

}  // namespace penrelief
