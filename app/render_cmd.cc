// penrelief render: the drawing (SVG), its preview (PNG), a stroke dump and stats.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/cli.h"
#include "app/report.h"
#include "app/toolpath_report.h"
#include "core/atomic_file.h"
#include "core/color.h"
#include "core/data_dir.h"
#include "core/error.h"
#include "core/json.h"
#include "core/png_io.h"
#include "core/timer.h"
#include "gl/context.h"
#include "machine/gcode_header.h"
#include "machine/profile.h"
#include "render/gl/pipeline_gl.h"
#include "render/lines/hachure_stage.h"
#include "render/lines/stroke_io.h"
#include "render/scene/machine_view.h"
#include "render/scene/pipeline.h"
#include "render/scene/starter_scene.h"
#include "viewer/page_drawing.h"

namespace penrelief::app {
namespace {

void WriteStrokeCounts(JsonWriter& w, const lines::StrokeSet& set, bool withLength) {
  std::array<size_t, lines::kStrokeClassCount> count{};
  std::array<size_t, lines::kStrokeClassCount> points{};
  for (const lines::StrokeSet::Stroke& s : set.strokes) {
    ++count[static_cast<int>(s.cls)];
    points[static_cast<int>(s.cls)] += s.count;
  }
  std::array<double, lines::kStrokeClassCount> len = lines::PageLengthMm(set);
  w.BeginObject();
  for (lines::StrokeClass c : {lines::StrokeClass::Silhouette, lines::StrokeClass::FormLine,
                               lines::StrokeClass::Skeleton, lines::StrokeClass::Water}) {
    int i = static_cast<int>(c);
    if ((c == lines::StrokeClass::Skeleton || c == lines::StrokeClass::Water) && count[i] == 0)
      continue;
    w.Key(lines::StrokeClassName(c)).BeginObject();
    w.Key("strokes").Int(static_cast<int64_t>(count[i]));
    w.Key("points").Int(static_cast<int64_t>(points[i]));
    if (withLength) w.Key("length_mm").Number(len[i], 1);
    w.EndObject();
  }
  w.EndObject();
}

// What a render draws: the scene (for the machine with --machine), the
// profile when a toolpath or the machine's page is asked for, and the back end.
struct RenderInput {
  scene::Scene scene;
  std::optional<machine::MachineProfile> machine;
  bool gl = false;
};

// Checks the outputs and options, then loads the profile and the scene; a
// usage Error names the first thing wrong.
RenderInput LoadRenderInput(const std::string& scenePath, const RenderOutputs& outs,
                            const std::optional<std::string>& demCrs) {
  CheckOutputPaths({{outs.svg, "the drawing"},
                    {outs.png.value_or(""), "the preview"},
                    {outs.strokes.value_or(""), "the stroke dump"},
                    {outs.stats.value_or(""), "the stats"},
                    {outs.gcode.value_or(""), "the G-code"},
                    {outs.planSvg.value_or(""), "the plan SVG"},
                    {outs.tone.value_or(""), "the tone image"}});
  if (outs.planSvg && !outs.gcode) ThrowUsage("render: --plan needs --gcode");
  RenderInput in;
  if (outs.gcode || outs.drawForMachine)
    in.machine = machine::LoadMachine(outs.machine.value_or(machine::DefaultMachinePath()));
  in.gl = outs.backend == "gl";
  if (!in.gl && outs.backend != "cpu")
    ThrowUsage("render: --backend must be cpu or gl, not '" + outs.backend + "'");
  if (demCrs && scene::IsSceneFile(scenePath))
    ThrowUsage("render: --crs is for a DEM drawn without a scene; in a scene file set dem.crs");
  // A DEM without a scene gets the starter scene's default view (penrelief scene).
  in.scene = scene::IsSceneFile(scenePath) ? scene::LoadScene(scenePath)
                                           : scene::StarterScene(scenePath, demCrs);
  if (outs.drawForMachine) in.scene = scene::SceneForMachine(in.scene, *in.machine);
  if (in.gl && in.scene.hachures.method == lines::DrawMethod::Hachures)
    ThrowUsage(
        "render: --backend gl draws style.method = \"drainage\" only; use --backend cpu "
        "for hachures");
  if (in.gl && in.scene.view.orthographic)
    ThrowUsage(
        "render: --backend gl draws perspective views only; use --backend cpu for "
        "view.projection = \"orthographic\"");
  return in;
}

// The drawing with the mask (and, `withInk`, the preview's ink) on the GPU,
// whose figures stay in `glDrawing`; needs a current context.
scene::DrawingJob DrawWithGl(const scene::Scene& scene, bool withInk,
                             std::optional<render_gl::GlDrawing>& glDrawing) {
  scene::MeshJob mesh = scene::BuildMeshJob(scene);
  glDrawing = render_gl::DrawStrokesGl(mesh, scene.tessellation, scene.style, scene.mask, withInk);
  return scene::AssembleDrawingJob(scene, std::move(mesh), std::move(glDrawing->drawing));
}

// Every output's bytes, encoded before any is committed (so a failure, say
// out of memory, leaves none behind): the SVG, the largest, goes to its
// temporary file as it is encoded. And the seconds each stage took.
struct RenderEncoded {
  std::unique_ptr<AtomicFile> svg;
  std::string png, tone, strokes, planSvg, stats;
  std::optional<toolpath::ToolpathResult> toolpath;
  double svgSeconds = 0, pngSeconds = 0, jsonSeconds = 0, toolpathSeconds = 0;
};

// The SVG, the PNG preview (the GPU's ink when it made one for one pen), the
// target tone and the stroke dump, as asked, each lap of `timer` timed.
void EncodeDrawing(const RenderInput& in, const RenderOutputs& outs, const scene::DrawingJob& job,
                   const std::optional<render_gl::GlDrawing>& glDrawing, bool pens, Timer& timer,
                   RenderEncoded& enc) {
  const terrain::Camera& camera = job.mesh.camera;
  lines::SvgParams svgParams;
  svgParams.widthStepPt = in.scene.svgWidthStepPt;
  svgParams.title = "penrelief: " + in.scene.path;
  if (pens) svgParams.pens = scene::PenLayers(in.scene, *in.machine, job.drawing.visible);
  enc.svg = std::make_unique<AtomicFile>(outs.svg);
  lines::WriteSvg(job.drawing.visible, svgParams,
                  [&](std::string_view piece) { enc.svg->Append(piece); });
  enc.svgSeconds = timer.Lap();
  if (outs.png) {
    enc.png = EncodePng(glDrawing && !pens
                            ? *glDrawing->ink
                            : lines::RasterizePreview(job.drawing.visible, camera, svgParams.pens));
  }
  enc.pngSeconds = timer.Lap();
  if (outs.tone && job.mesh.terrain.surface)
    enc.tone = EncodePng(lines::TargetTone(*job.mesh.terrain.surface, job.mesh.mesh, camera,
                                           in.scene.style, in.scene.hachures, in.scene.mask));
  else if (outs.tone)
    enc.tone = EncodePng(Image(camera.width(), camera.height(), 1, 255));
  if (outs.strokes) enc.strokes = lines::EncodeStrokesJson(job.drawing.visible);
  enc.jsonSeconds = timer.Lap();
}

// The toolpath for the machine (pens in the scene's order with `pens`) and its
// plan SVG, when --gcode asks for them.
void PlanToolpath(const RenderInput& in, const RenderOutputs& outs, const scene::DrawingJob& job,
                  bool pens, RenderEncoded& enc) {
  if (!in.machine || !outs.gcode) return;
  const toolpath::Drawing drawing = viewer::DrawingFromStrokes(job.drawing.visible);
  toolpath::ToolpathParams params;
  std::map<std::string, std::string> layerPens;
  if (pens) {
    params.penOrder = in.scene.penOrder;
    layerPens = in.scene.layerPens;
  }
  enc.toolpath = toolpath::BuildPenPlan(drawing, *in.machine, params, outs.stats.has_value(),
                                        toolpath::PensForLayers(drawing, *in.machine, layerPens));
  if (outs.planSvg) enc.planSvg = toolpath::EncodePlanSvg(enc.toolpath->plan, *in.machine, false);
}

// The GPU's renderer, counts and stage seconds (the ink's with a PNG).
void WriteGlStats(JsonWriter& w, const gl::Context& context, const render_gl::GlStageTimes& t,
                  bool png) {
  w.Key("gl_renderer").String(context.Renderer());
  w.Key("gl").BeginObject();
  w.Key("patches").Int(static_cast<int64_t>(t.glPatches));
  w.Key("segments").Int(static_cast<int64_t>(t.segments));
  w.Key("plan_s").Number(t.plan, 4);
  w.Key("mask_gpu_s").Number(t.maskGpu, 4);
  w.Key("mask_read_s").Number(t.maskRead, 4);
  if (png) {
    w.Key("strokes_gpu_s").Number(t.strokesGpu, 4);
    w.Key("ink_read_s").Number(t.inkRead, 4);
  }
  w.EndObject();
}

// "timings_s": every stage from the DEM to the outputs that were asked for.
void WriteRenderTimings(JsonWriter& w, const scene::Scene& scene, const RenderOutputs& outs,
                        const scene::DrawingJob& job, const RenderEncoded& enc) {
  w.Key("timings_s").BeginObject();
  WriteStageTimes(w, job.mesh.times);
  w.Key("mask").Number(job.drawing.times.mask, 4);
  w.Key("silhouettes").Number(job.drawing.times.silhouettes, 4);
  w.Key("form_lines").Number(job.drawing.times.formLines, 4);
  w.Key("visibility").Number(job.drawing.times.visibility, 4);
  if (scene.hachures.skeleton.enabled) w.Key("skeleton").Number(job.drawing.times.skeleton, 4);
  w.Key("svg").Number(enc.svgSeconds, 4);
  if (outs.png) w.Key("png").Number(enc.pngSeconds, 4);
  if (outs.strokes) w.Key("stroke_dump").Number(enc.jsonSeconds, 4);
  if (enc.toolpath) w.Key("toolpath").Number(enc.toolpathSeconds, 4);
  w.Key("dem_to_strokes").Number(job.mesh.times.Total() + job.drawing.times.Total(), 4);
  w.EndObject();
}

// The page's size, and its affine map from CRS metres where the view has one.
void WritePagePlacement(JsonWriter& w, const terrain::Camera& camera) {
  w.Key("page_mm")
      .BeginArray()
      .Number(camera.pageWidthMm(), 3)
      .Number(camera.pageHeightMm(), 3)
      .EndArray();
  if (std::optional<terrain::PageFromCrs> a = camera.PageFromCrsAffine()) {
    // x_mm = a E + b N + c, y_mm = d E + e N + f (CRS metres).
    w.Key("page_from_crs").BeginObject();
    w.Key("a").Number(a->a, 12).Key("b").Number(a->b, 12).Key("c").Number(a->c, 6);
    w.Key("d").Number(a->d, 12).Key("e").Number(a->e, 12).Key("f").Number(a->f, 6);
    w.EndObject();
  }
}

// --stats: the render's JSON report (timings, terrain, strokes, toolpath, warnings).
std::string EncodeRenderStats(const RenderInput& in, const RenderOutputs& outs,
                              const scene::DrawingJob& job, const gl::Context* context,
                              const std::optional<render_gl::GlDrawing>& glDrawing,
                              const RenderEncoded& enc) {
  const scene::Scene& scene = in.scene;
  JsonWriter w;
  w.BeginObject();
  w.Key("scene").String(scene.path);
  w.Key("backend").String(outs.backend);
  if (glDrawing) WriteGlStats(w, *context, glDrawing->gl, outs.png.has_value());
  WriteTerrainReport(w, job.mesh);
  WriteRenderTimings(w, scene, outs, job, enc);
  WritePagePlacement(w, job.mesh.camera);
  w.Key("drainage_edges").Int(static_cast<int64_t>(job.drawing.formLines.drainageEdges));
  w.Key("drawn_drainage_edges").Int(static_cast<int64_t>(job.drawing.formLines.drawnEdges));
  w.Key("visibility_samples").Int(static_cast<int64_t>(job.drawing.clip.samples));
  if (scene.hachures.method == lines::DrawMethod::Hachures) {
    WriteHachureReport(w, job.drawing.hachures);
    WriteContourReport(w, job.drawing.contour);
    if (scene.hachures.skeleton.enabled || scene.hachures.rivers.enabled)
      WriteSkeletonReport(w, job.drawing.skeleton);
  }
  w.Key("strokes_on_surface");
  WriteStrokeCounts(w, job.drawing.candidates, false);
  w.Key("strokes_visible");
  WriteStrokeCounts(w, job.drawing.visible, true);
  if (enc.toolpath) {
    w.Key("toolpath");
    WriteToolpathStats(w, enc.toolpath->stats, *in.machine);
  }
  WriteWarnings(w, job.warnings);
  w.EndObject();
  return w.str();
}

// Writes each output that was asked for, each by temporary file and rename.
void WriteRenderOutputs(const RenderOutputs& outs, RenderEncoded& enc) {
  enc.svg->Commit();
  if (outs.png) WriteFileAtomic(*outs.png, enc.png);
  if (outs.strokes) WriteFileAtomic(*outs.strokes, enc.strokes);
  if (outs.stats) WriteFileAtomic(*outs.stats, enc.stats);
  if (enc.toolpath) WriteFileAtomic(*outs.gcode, enc.toolpath->gcode);
  if (outs.planSvg) WriteFileAtomic(*outs.planSvg, enc.planSvg);
  if (outs.tone) WriteFileAtomic(*outs.tone, enc.tone);
}

}  // namespace

int RenderScene(const std::string& scenePath, const RenderOutputs& outs,
                const std::optional<std::string>& demCrs) {
  const RenderInput in = LoadRenderInput(scenePath, outs, demCrs);
  // The GL context comes first: without one, nothing is computed or written.
  std::unique_ptr<gl::Context> context;
  if (in.gl) context = gl::CreateHeadless();
  std::optional<render_gl::GlDrawing> glDrawing;
  scene::DrawingJob job = in.gl ? DrawWithGl(in.scene, outs.png.has_value(), glDrawing)
                                : scene::BuildDrawingJob(in.scene);
  const bool pens = outs.drawForMachine && !in.scene.layerPens.empty();
  if (!in.scene.layerPens.empty() && !outs.drawForMachine)
    job.warnings.push_back(
        "the scene's [pens] apply with --machine (a profile with those pens); this drawing is for "
        "one black pen");
  PrintWarnings(job.warnings);

  Timer timer;
  RenderEncoded enc;
  EncodeDrawing(in, outs, job, glDrawing, pens, timer, enc);
  PlanToolpath(in, outs, job, pens, enc);
  enc.toolpathSeconds = timer.Lap();
  if (outs.stats) enc.stats = EncodeRenderStats(in, outs, job, context.get(), glDrawing, enc);
  WriteRenderOutputs(outs, enc);
  size_t pieces = job.drawing.visible.strokes.size();
  std::printf("penrelief render: %zu visible stroke pieces in %.3f s -> %s\n", pieces,
              job.mesh.times.Total() + job.drawing.times.Total(), outs.svg.c_str());
  if (enc.toolpath) PrintToolpathSummary(enc.toolpath->stats, *outs.gcode, *in.machine);
  return 0;
}

CommandSpec RenderSpec() {
  CommandSpec spec{
      "render",
      "penrelief render SCENE.toml|DEM -o out.svg [--png out.png] [--strokes out.json] "
      "[--stats stats.json] [--gcode out.gcode [--machine machines/X.toml] "
      "[--plan plan.svg]] [--tone tone.png] [--backend cpu|gl] [--crs CRS]",
      1,
      {"-o", "--png", "--strokes", "--stats", "--gcode", "--machine", "--plan", "--tone",
       "--backend", "--crs"},
      {},
      {{"--output", "-o"}}};
  spec.brief = "draw a scene, or a DEM's default view, as pen-and-ink SVG";
  spec.summary =
      "Draw the scene (or a DEM's default view): silhouettes and form lines or hachures as SVG, "
      "an ink preview, a stroke dump, stats, and optionally the toolpath for a machine.";
  spec.Describe("-o", "the drawing (SVG, page millimetres), required", "", "OUT.svg")
      .Describe("--png", "an anti-aliased ink preview", "", "OUT.png")
      .Describe("--strokes", "the visible strokes as JSON, for `penrelief toolpath`", "",
                "OUT.json")
      .Describe("--stats", "stage timings, stroke counts and terrain facts (JSON)", "", "OUT.json")
      .Describe("--gcode", "also make the toolpath for --machine (GRBL G-code)", "", "OUT.gcode")
      .Describe("--machine",
                "make the drawing for this machine (its area and pen) and the toolpath for it",
                kDefaultMachineHelp, "MACHINE.toml")
      .Describe("--plan", "the toolpath's plan as SVG (with --gcode)", "", "OUT.svg")
      .Describe("--tone", "the target tone, W / MW per pixel, as PNG", "", "OUT.png")
      .Describe("--backend",
                "where the mask and the PNG are made: cpu, or gl for a perspective view drawn with "
                "drainage",
                "cpu", "cpu|gl")
      .Describe("--crs", "with a DEM instead of a scene: the CRS of a raster that has none", "",
                "CRS");
  return spec;
}

int RunRender(const std::vector<std::string>& argv) {
  const CommandSpec spec = RenderSpec();
  ParsedArgs args = ParseArgs(spec, argv);
  std::optional<std::string> out = args.Value("-o");
  if (!out) ThrowUsage("render: -o out.svg is required; usage: " + spec.usage);
  // --machine makes the drawing for that machine (its area and pen).
  return RenderScene(args.positional[0],
                     {*out, args.Value("--png"), args.Value("--strokes"), args.Value("--stats"),
                      args.Value("--gcode"), args.Value("--machine"), args.Value("--plan"),
                      args.Value("--backend").value_or("cpu"), args.Value("--tone"),
                      args.Value("--machine").has_value()},
                     args.Value("--crs"));
}

CommandSpec DemoSpec() {
  CommandSpec spec{
      "demo", "penrelief demo [--out DIR] [--scene SCENE.toml]", 0, {"--out", "--scene"}, {}, {}};
  spec.brief = "the whole chain: render, toolpath and a simulated plot, into a folder";
  spec.summary =
      "The whole chain into DIR: render the scene, make its toolpath for the default machine, "
      "and plot it on the simulator.";
  spec.Describe("--out", "the output folder (made when missing)", "out", "DIR")
      .Describe("--scene", "the scene to draw", "the bundled scenes/plot_a4_hachures.toml",
                "SCENE.toml");
  return spec;
}

int RunDemo(const std::vector<std::string>& argv) {
  ParsedArgs args = ParseArgs(DemoSpec(), argv);
  std::string dir = args.Value("--out").value_or("out");
  // The demo makes its own folder (render does not: a missing folder there is a mistake).
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) ThrowUsage(dir + ": cannot create the demo's output folder: " + ec.message());
  // Figure 13's view drawn with hachures for the default machine's pen
  // (issue 22); --scene scenes/plot_a4.toml plots the paper's drainage method.
  std::string scene = args.Value("--scene").value_or(DataPath("scenes/plot_a4_hachures.toml"));
  std::string stem = dir + "/" + std::filesystem::path(scene).stem().string();
  // The whole chain: the drawing, its toolpath for the default machine, and
  // the plot on the simulator, through the same streaming code a real plot uses.
  int rc =
      RenderScene(scene, {stem + ".svg", stem + ".png", std::nullopt, stem + "_stats.json",
                          stem + ".gcode", std::nullopt, std::nullopt, "cpu", std::nullopt, false});
  if (rc != 0) return rc;
  rc = RunPlot(
      {stem + ".gcode", "--sim", "--png", stem + "_ink.png", "--report", stem + "_plot.json"});
  if (rc != 0) return rc;
  std::printf(
      "penrelief demo: wrote %s.svg (drawing), %s.png (preview), %s_stats.json, %s.gcode "
      "(for %s), %s_ink.png and %s_plot.json (the simulator's paper and report)\n",
      stem.c_str(), stem.c_str(), stem.c_str(), stem.c_str(), machine::DefaultMachinePath().c_str(),
      stem.c_str(), stem.c_str());
  return 0;
}

}  // namespace penrelief::app
