// The simulator window (under Xvfb here, Mesa llvmpipe): frame time at 100x
// on the plot_a4 job, its last frame against the headless ink, and planner
// starvation with the window open against headless on Figure 13 at 115200
// baud (virtual clock), with the canvases compared byte for byte.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "bench/bench.h"
#include "core/atomic_file.h"
#include "core/png_io.h"
#include "core/timer.h"
#include "drivers/gcode_job.h"
#include "drivers/plot.h"
#include "drivers/transport.h"
#include "machine/profile.h"
#include "render/lines/stroke_io.h"
#include "render/scene/pipeline.h"
#include "render/scene/scene.h"
#include "simulator/machine_config.h"
#include "simulator/outputs.h"
#include "simulator/simulator.h"
#include "toolpath/strokes_json.h"
#include "toolpath/toolpath.h"
#include "viewer/frame_compare.h"
#include "viewer/plot_window.h"

namespace penrelief::bench {
namespace {

drivers::GcodeJob SceneJob(const std::string& scene, const machine::MachineProfile& m) {
  scene::DrawingJob d = scene::BuildDrawingJob(
      scene::LoadScene(std::string(PENRELIEF_SOURCE_DIR) + "/scenes/" + scene));
  // Through the stroke dump, as the toolpath benchmark does.
  toolpath::ToolpathResult t = toolpath::BuildPenPlan(
      toolpath::ParseStrokesJson(lines::EncodeStrokesJson(d.drawing.visible), scene), m,
      toolpath::ToolpathParams{}, false);
  return drivers::ParseJob(t.gcode, scene, m);
}

struct Run {
  double wallS = 0;
  sim::SimReport report;
  std::vector<uint8_t> canvas;
  std::vector<double> frameMs;
  double iou = -1;
  drivers::StopKind stop = drivers::StopKind::Finished;
};

// One plot on the simulator; with a window at `factor` when `window`, stopped
// after `limitS` of wall time when > 0, its last frame compared with the paper.
Run PlotOnce(const drivers::GcodeJob& job, const machine::MachineProfile& m, bool window,
             double factor, double limitS, const std::string& shot) {
  const sim::SimConfig config = sim::ConfigFromMachine(m);
  sim::Simulator device(config);
  std::unique_ptr<drivers::Transport> raw = drivers::OpenSimulator(device);
  drivers::PlotOptions opt;
  opt.machine = m;
  opt.device = "simulator";
  const double start = SteadySeconds();
  if (limitS > 0) opt.interrupted = [&] { return SteadySeconds() - start > limitS; };
  Run run;
  if (window) {
    viewer::PlotWindowOptions wo;
    wo.title = "penrelief: bench";
    wo.exitWhenDone = true;
    wo.timeFactor = factor;
    if (!shot.empty()) wo.screenshot = shot;
    viewer::PlotWindow w(m, wo);
    std::unique_ptr<drivers::Transport> link = w.WatchSimulator(device, *raw);
    w.Hook(opt);
    drivers::PlotResult r = w.Run([&] { return drivers::PlotJob(*link, job, opt); });
    run.stop = r.stream.stop;
    run.frameMs = w.Stats().workMs;
  } else {
    run.stop = drivers::PlotJob(*raw, job, opt).stream.stop;
  }
  run.wallS = SteadySeconds() - start;
  run.report = device.Report();
  run.canvas = device.Canvas();
  if (window && !shot.empty()) {
    Image frame = DecodePng(ReadFile(shot), shot);
    run.iou = viewer::CompareInk(frame, sim::CanvasImage(device), config.canvasWidthMm,
                                 config.canvasHeightMm)
                  .iou;
  }
  return run;
}

std::string Pct(const sim::SimReport& r) {
  return Fixed(r.plotSeconds > 0 ? 100 * r.starvationSeconds / r.plotSeconds : 0, 4);
}

}  // namespace

void BenchSimWindow(const Options& opt) {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) {
    std::printf("simwindow: skipped, no DISPLAY (run the bench under xvfb-run -a)\n");
    return;
  }
  const machine::MachineProfile m = machine::LoadMachine(machine::DefaultMachinePath());
  const std::string& dir = opt.scratch;
  Table t({"job", "run", "wall s", "virtual plot s", "starvation %", "frames", "median frame ms",
           "p90 frame ms", "last frame IoU vs ink", "canvas = headless"});
  auto row = [&](const std::string& name, const std::string& how, const Run& r, const Run* base) {
    std::vector<double> f = r.frameMs;
    std::sort(f.begin(), f.end());
    const std::string p90 = f.empty() ? "-" : Fixed(f[f.size() * 9 / 10], 1);
    t.Add({name, how, Fixed(r.wallS, 1), Fixed(r.report.plotSeconds, 1), Pct(r.report),
           std::to_string(f.size()), f.empty() ? "-" : Fixed(Median(f), 1), p90,
           r.iou >= 0 ? Fixed(r.iou, 4) : "-",
           base ? (r.canvas == base->canvas ? "yes" : "no") : "-"});
  };
  const drivers::GcodeJob a4 = SceneJob("plot_a4.toml", m);
  Run fps = PlotOnce(a4, m, true, 100, 20, "");
  row("plot_a4", "window 100x, first 20 s", fps, nullptr);
  Run a4Head = PlotOnce(a4, m, false, 0, 0, "");
  row("plot_a4", "headless", a4Head, nullptr);
  Run a4Win = PlotOnce(a4, m, true, 0, 0, dir + "/simwindow_plot_a4.png");
  row("plot_a4", "window max", a4Win, &a4Head);
  const drivers::GcodeJob fig13 = SceneJob("fig13.toml", m);
  Run f13Head = PlotOnce(fig13, m, false, 0, 0, "");
  row("fig13", "headless", f13Head, nullptr);
  Run f13Win = PlotOnce(fig13, m, true, 0, 0, dir + "/simwindow_fig13.png");
  row("fig13", "window max", f13Win, &f13Head);
  Emit(opt, "simwindow",
       "Simulator window under Xvfb (llvmpipe): frame time, last frame vs ink, starvation at "
       "115200 baud",
       t);
}

}  // namespace penrelief::bench
