// penrelief render: the drawing (SVG), its preview (PNG), a stroke dump and stats.
#include <cstdio>
#include <filesystem>
#include <optional>

#include "app/cli.h"
#include "app/report.h"
#include "app/toolpath_report.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json.h"
#include "core/machine.h"
#include "core/png_io.h"
#include "core/timer.h"
#include "render/pipeline.h"
#include "render/stroke_io.h"

namespace penrelief {
namespace {

void WriteStrokeCounts(JsonWriter& w, const StrokeSet& set, bool withLength) {
  std::array<size_t, kStrokeClassCount> count{};
  std::array<size_t, kStrokeClassCount> points{};
  for (const StrokeSet::Stroke& s : set.strokes) {
    ++count[static_cast<int>(s.cls)];
    points[static_cast<int>(s.cls)] += s.count;
  }
  std::array<double, kStrokeClassCount> len = PageLengthMm(set);
  w.BeginObject();
  for (StrokeClass c : {StrokeClass::Silhouette, StrokeClass::FormLine}) {
    int i = static_cast<int>(c);
    w.Key(StrokeClassName(c)).BeginObject();
    w.Key("strokes").Int(static_cast<int64_t>(count[i]));
    w.Key("points").Int(static_cast<int64_t>(points[i]));
    if (withLength) w.Key("length_mm").Number(len[i], 1);
    w.EndObject();
  }
  w.EndObject();
}

}  // namespace

int RenderScene(const std::string& scenePath, const RenderOutputs& outs) {
  CheckOutputPaths({{outs.svg, "the drawing"},
                    {outs.png.value_or(""), "the preview"},
                    {outs.strokes.value_or(""), "the stroke dump"},
                    {outs.stats.value_or(""), "the stats"},
                    {outs.gcode.value_or(""), "the G-code"},
                    {outs.planSvg.value_or(""), "the plan SVG"}});
  if (outs.planSvg && !outs.gcode) ThrowUsage("render: --plan needs --gcode");
  std::optional<MachineProfile> machine;
  if (outs.gcode) machine = LoadMachine(outs.machine.value_or(DefaultMachinePath()));

  Scene scene = LoadScene(scenePath);
  DrawingJob job = BuildDrawingJob(scene);
  PrintWarnings(job.warnings);
  const Camera& camera = job.mesh.camera;

  // Every output is encoded before any is written, so a failure (say, out of
  // memory) leaves none behind.
  Timer timer;
  SvgParams svgParams;
  svgParams.widthStepPt = scene.svgWidthStepPt;
  svgParams.title = "penrelief: " + scene.path;
  std::string svg = EncodeSvg(job.drawing.visible, svgParams);
  double svgSeconds = timer.Lap();
  std::string png;
  if (outs.png) {
    png = EncodePng(RasterizePreview(job.drawing.visible, camera));
  }
  double pngSeconds = timer.Lap();
  std::string strokes;
  if (outs.strokes) strokes = EncodeStrokesJson(job.drawing.visible);
  double jsonSeconds = timer.Lap();
  std::optional<ToolpathResult> toolpath;
  std::string planSvg;
  if (machine) {
    toolpath = BuildPenPlan(DrawingFromStrokes(job.drawing.visible), *machine, ToolpathParams{},
                            outs.stats.has_value());
    if (outs.planSvg) planSvg = EncodePlanSvg(toolpath->plan, *machine, false);
  }
  double toolpathSeconds = timer.Lap();

  std::string stats;
  if (outs.stats) {
    JsonWriter w;
    w.BeginObject();
    w.Key("scene").String(scene.path);
    WriteTerrainReport(w, job.mesh);
    w.Key("timings_s").BeginObject();
    WriteStageTimes(w, job.mesh.times);
    w.Key("mask").Number(job.drawing.times.mask, 4);
    w.Key("silhouettes").Number(job.drawing.times.silhouettes, 4);
    w.Key("form_lines").Number(job.drawing.times.formLines, 4);
    w.Key("visibility").Number(job.drawing.times.visibility, 4);
    w.Key("svg").Number(svgSeconds, 4);
    if (outs.png) w.Key("png").Number(pngSeconds, 4);
    if (outs.strokes) w.Key("stroke_dump").Number(jsonSeconds, 4);
    if (toolpath) w.Key("toolpath").Number(toolpathSeconds, 4);
    w.Key("dem_to_strokes").Number(job.mesh.times.Total() + job.drawing.times.Total(), 4);
    w.EndObject();
    w.Key("page_mm")
        .BeginArray()
        .Number(camera.pageWidthMm(), 3)
        .Number(camera.pageHeightMm(), 3)
        .EndArray();
    w.Key("drainage_edges").Int(static_cast<int64_t>(job.drawing.formLines.drainageEdges));
    w.Key("drawn_drainage_edges").Int(static_cast<int64_t>(job.drawing.formLines.drawnEdges));
    w.Key("visibility_samples").Int(static_cast<int64_t>(job.drawing.clip.samples));
    w.Key("strokes_on_surface");
    WriteStrokeCounts(w, job.drawing.candidates, false);
    w.Key("strokes_visible");
    WriteStrokeCounts(w, job.drawing.visible, true);
    if (toolpath) {
      w.Key("toolpath");
      WriteToolpathStats(w, toolpath->stats, *machine);
    }
    WriteWarnings(w, job.warnings);
    w.EndObject();
    stats = w.str();
  }
  WriteFileAtomic(outs.svg, svg);
  if (outs.png) WriteFileAtomic(*outs.png, png);
  if (outs.strokes) WriteFileAtomic(*outs.strokes, strokes);
  if (outs.stats) WriteFileAtomic(*outs.stats, stats);
  if (toolpath) WriteFileAtomic(*outs.gcode, toolpath->gcode);
  if (outs.planSvg) WriteFileAtomic(*outs.planSvg, planSvg);
  size_t pieces = job.drawing.visible.strokes.size();
  std::printf("penrelief render: %zu visible stroke pieces in %.3f s -> %s\n", pieces,
              job.mesh.times.Total() + job.drawing.times.Total(), outs.svg.c_str());
  if (toolpath) PrintToolpathSummary(toolpath->stats, *outs.gcode);
  return 0;
}

int RunRender(const std::vector<std::string>& argv) {
  CommandSpec spec{"render",
                   "penrelief render SCENE.toml -o out.svg [--png out.png] [--strokes out.json] "
                   "[--stats stats.json] [--gcode out.gcode [--machine machines/X.toml] "
                   "[--plan plan.svg]]",
                   1,
                   {"-o", "--png", "--strokes", "--stats", "--gcode", "--machine", "--plan"},
                   {},
                   {{"--output", "-o"}}};
  spec.summary =
      "Draw the scene: silhouettes and form lines as SVG, an ink preview, a stroke dump, stats, "
      "and optionally the toolpath for a machine.";
  spec.Describe("-o", "the drawing (SVG, page millimetres), required", "", "PATH")
      .Describe("--png", "an anti-aliased ink preview", "", "PATH")
      .Describe("--strokes", "the visible strokes as JSON, for `penrelief toolpath`", "", "PATH")
      .Describe("--stats", "stage timings, stroke counts and terrain facts (JSON)", "", "PATH")
      .Describe("--gcode", "also make the toolpath for --machine (GRBL G-code)", "", "PATH")
      .Describe("--machine", "the machine profile for --gcode", "machines/grbl_servo_a4.toml",
                "PATH")
      .Describe("--plan", "the toolpath's plan as SVG (with --gcode)", "", "PATH");
  ParsedArgs args = ParseArgs(spec, argv);
  std::optional<std::string> out = args.Value("-o");
  if (!out) ThrowUsage("render: -o out.svg is required; usage: " + spec.usage);
  if (args.Value("--machine") && !args.Value("--gcode"))
    ThrowUsage("render: --machine needs --gcode; usage: " + spec.usage);
  return RenderScene(args.positional[0],
                     {*out, args.Value("--png"), args.Value("--strokes"), args.Value("--stats"),
                      args.Value("--gcode"), args.Value("--machine"), args.Value("--plan")});
}

int RunDemo(const std::vector<std::string>& argv) {
  CommandSpec spec{
      "demo", "penrelief demo [--out DIR] [--scene SCENE.toml]", 0, {"--out", "--scene"}, {}, {}};
  spec.summary =
      "The whole chain into DIR: render the scene, make its toolpath for the default machine, "
      "and plot it on the simulator.";
  spec.Describe("--out", "the output folder (made when missing)", "out", "DIR")
      .Describe("--scene", "the scene to draw", "scenes/fig13.toml", "PATH");
  ParsedArgs args = ParseArgs(spec, argv);
  std::string dir = args.Value("--out").value_or("out");
  // The demo makes its own folder (render does not: a missing folder there is a mistake).
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) ThrowUsage(dir + ": cannot create the demo's output folder: " + ec.message());
  std::string scene =
      args.Value("--scene").value_or(std::string(PENRELIEF_SOURCE_DIR) + "/scenes/fig13.toml");
  std::string stem = dir + "/fig13";
  if (args.Value("--scene")) {
    std::string name = std::filesystem::path(scene).stem().string();
    stem = dir + "/" + name;
  }
  // The whole chain: the drawing, its toolpath for the default machine, and
  // the plot on the simulator, through the same streaming code a real plot uses.
  int rc = RenderScene(scene, {stem + ".svg", stem + ".png", std::nullopt, stem + "_stats.json",
                               stem + ".gcode", std::nullopt, std::nullopt});
  if (rc != 0) return rc;
  rc = RunPlot(
      {stem + ".gcode", "--sim", "--png", stem + "_ink.png", "--report", stem + "_plot.json"});
  if (rc != 0) return rc;
  std::printf(
      "penrelief demo: wrote %s.svg (drawing), %s.png (preview), %s_stats.json, %s.gcode "
      "(for %s), %s_ink.png and %s_plot.json (the simulator's paper and report)\n",
      stem.c_str(), stem.c_str(), stem.c_str(), stem.c_str(), DefaultMachinePath().c_str(),
      stem.c_str(), stem.c_str());
  return 0;
}

}  // namespace penrelief
