// The GL back end beside the CPU path (same scene, same run, medians): the
// mask's agreement, visible length and PNG IoU on every bundled figure, and
// the times of the mask, the strokes, a restyle, a coarse orbit frame and the
// full-quality refresh. Headless (EGL); on this machine that is llvmpipe.
#include <cstdio>
#include <fstream>

#include "bench/bench.h"
#include "core/timer.h"
#include "gl/context.h"
#include "render/gl/pipeline_gl.h"
#include "render/gl/preview_model.h"
#include "render/gl/surface_mask.h"
#include "render/lines/mask_compare.h"
#include "render/lines/stroke_io.h"

namespace penrelief::bench {
namespace {

void Agreement(const Options& opt) {
  Table t({"scene", "mask agreement %", "silhouettes GL/CPU length", "form lines GL/CPU length",
           "PNG ink IoU"});
  for (const char* name : {"fig13", "fig14", "fig15", "fig16", "fig17", "plot_a4"}) {
    scene::Scene scene =
        scene::LoadScene(std::string(PENRELIEF_SOURCE_DIR) + "/scenes/" + name + ".toml");
    scene::DrawingJob cpu = scene::BuildDrawingJob(scene);
    const terrain::Camera& cam = cpu.mesh.camera;
    mesh::DepthRaster cpuMask = mesh::RasterizeDepth(cpu.mesh.mesh, cam, scene.mask.supersample);
    mesh::DepthRaster gpuMask = render_gl::RasterizeDepthGl(
        *cpu.mesh.terrain.surface, cam, scene.tessellation, scene.mask.supersample);
    lines::MaskAgreement a = lines::CompareMasks(cpuMask, gpuMask, scene.mask.depthTolerance);
    render_gl::GlDrawing gl =
        render_gl::DrawStrokesGl(cpu.mesh, scene.tessellation, scene.style, scene.mask, true);
    auto lc = lines::PageLengthMm(cpu.drawing.visible),
         lg = lines::PageLengthMm(gl.drawing.visible);
    Image cpuInk = lines::RasterizePreview(cpu.drawing.visible, cam);
    t.Add({name, Fixed(100.0 * a.Share(), 3), Fixed(lg[0] / lc[0], 4), Fixed(lg[1] / lc[1], 4),
           Fixed(lines::InkIoU(cpuInk, *gl.ink), 4)});
  }
  Emit(opt, "gl_agreement", "GL against CPU: mask, visible length, PNG (full size)", t);
}

// Each step's seconds over the runs, the CPU's beside the GPU's.
struct GlTimes {
  std::vector<double> cpuMask, glMask, cpuInk, glInk, cpuRestyle, glRestyle, glRestyleFirst,
      glRestyleDraw, cpuOrbit, glOrbit, previewCpuOrbit, cpuRefresh, glRefresh, cpuSmallRefresh,
      glSmallRefresh;
};

// What every run times: fig13 at 1600 x 1000 drawn on the CPU, a second style
// to restyle to, the 800 x 500 view of the orbit frames, and a GL model of each view.
struct GlCase {
  const scene::Scene& scene;
  const scene::DrawingJob& cpu;
  const lines::StyleParams& other;
  const scene::Scene& small;
  render_gl::PreviewModel& model;
  render_gl::PreviewModel& smallModel;
};

// The mask on the CPU and on the GPU, and the strokes inked by each; returns
// the CPU's mask (for the restyle).
mesh::DepthRaster TimeMaskAndInk(const GlCase& c, Timer& t, GlTimes& times) {
  const terrain::Camera& cam = c.cpu.mesh.camera;
  mesh::DepthRaster d = mesh::RasterizeDepth(c.cpu.mesh.mesh, cam, c.scene.mask.supersample);
  times.cpuMask.push_back(t.Lap());
  render_gl::GlDrawing g =
      render_gl::DrawStrokesGl(c.cpu.mesh, c.scene.tessellation, c.scene.style, c.scene.mask, true);
  times.glMask.push_back(g.gl.plan + g.gl.maskGpu + g.gl.maskRead);
  times.glInk.push_back(g.gl.strokesGpu + g.gl.inkRead);
  t.Lap();
  Image ink = lines::RasterizePreview(c.cpu.drawing.visible, cam);
  times.cpuInk.push_back(t.Lap());
  return d;
}

// Restyle: the CPU extracts, clips and inks anew over mask `d`; the GL path
// changes uniforms and draws (run `k` alternates the two styles).
void TimeRestyle(const GlCase& c, int k, mesh::DepthRaster d, Timer& t, GlTimes& times) {
  const terrain::Camera& cam = c.cpu.mesh.camera;
  const lines::StyleParams& style = k % 2 ? c.scene.style : c.other;
  t.Lap();
  lines::StrokeDrawing restyled =
      lines::DrawStrokes(c.cpu.mesh.mesh, cam, style,
                         lines::VisibilityMask(std::move(d), cam, c.scene.mask.depthTolerance));
  Image restyledInk = lines::RasterizePreview(restyled.visible, cam);
  times.cpuRestyle.push_back(t.Lap());
  // The first restyle after a refresh lists each pixel's candidates; later
  // ones are one full-screen pass. Beside them, every stroke drawn again.
  auto restyleSeconds = [&](const lines::StyleParams& s) {
    t.Lap();
    c.model.Restyle(s);
    c.model.DrawPage();
    glFinish();
    return t.Lap();
  };
  const lines::StyleParams& back = k % 2 ? c.other : c.scene.style;
  times.glRestyleFirst.push_back(restyleSeconds(style));
  restyleSeconds(back);
  times.glRestyle.push_back(restyleSeconds(style));
  c.model.UseCandidateLists(false);
  restyleSeconds(back);
  times.glRestyleDraw.push_back(restyleSeconds(style));
  c.model.UseCandidateLists(true);
}

// A coarse orbit frame at 800 x 500, the view turned by half a degree (run
// `k`), on the CPU, in GL, and as the preview draws it with --coarse cpu;
// returns the last view.
terrain::ViewParams TimeOrbit(const GlCase& c, int k, Timer& t, GlTimes& times) {
  terrain::ViewParams v = c.small.view;
  v.azimuthDeg += 0.5 * (k + 1);
  t.Lap();
  {
    terrain::Camera cam(v, c.smallModel.camera().originXY());
    mesh::TessellationParams coarse = c.small.tessellation;
    coarse.facetsPerPixel = c.smallModel.coarseDensity();
    coarse.maxErrorPx = render_gl::kCoarseMaxErrorPx;
    mesh::SurfaceMesh m = mesh::Tessellate(c.smallModel.surface(), cam, coarse);
    lines::MaskParams mask = c.small.mask;
    mask.supersample = 1;  // as the preview's coarse frames
    lines::StrokeDrawing s = lines::DrawStrokes(m, cam, c.small.style, mask);
    Image i = lines::RasterizePreview(s.visible, cam);
  }
  times.cpuOrbit.push_back(t.Lap());
  c.smallModel.MoveCoarse(v);
  c.smallModel.DrawPage();
  glFinish();
  times.glOrbit.push_back(t.Lap());
  // The same frame as the preview draws it on a software rasterizer (--coarse cpu).
  c.smallModel.SetCoarseOnCpu(true);
  v.azimuthDeg += 0.25;
  t.Lap();
  c.smallModel.MoveCoarse(v);
  c.smallModel.DrawPage();
  glFinish();
  times.previewCpuOrbit.push_back(t.Lap());
  c.smallModel.SetCoarseOnCpu(false);
  return v;
}

// The full-quality refresh at 1600 x 1000, and at 800 x 500 after releasing
// the orbit at view `v`, on the CPU and in GL.
void TimeRefresh(const GlCase& c, const terrain::ViewParams& v, Timer& t, GlTimes& times) {
  {
    scene::DrawingJob j = scene::BuildDrawingJob(c.scene);
    Image i = lines::RasterizePreview(j.drawing.visible, j.mesh.camera);
  }
  times.cpuRefresh.push_back(t.Lap());
  c.model.Refresh(c.scene);
  c.model.DrawPage();
  glFinish();
  times.glRefresh.push_back(t.Lap());
  // The refresh after releasing the orbit, at 800 x 500.
  scene::Scene moved = c.small;
  moved.view = v;
  scene::DrawingJob j = scene::BuildDrawingJob(moved);
  Image i = lines::RasterizePreview(j.drawing.visible, j.mesh.camera);
  times.cpuSmallRefresh.push_back(t.Lap());
  c.smallModel.Refresh(moved);
  c.smallModel.DrawPage();
  glFinish();
  times.glSmallRefresh.push_back(t.Lap());
}

// The "gl_times" table: each step's CPU and GL medians.
void EmitGlTimes(const Options& opt, const std::string& renderer, const GlTimes& g) {
  Table t({"step (fig13)", "CPU median ms", "GL median ms"});
  t.Add({"mask 1600 x 1000, 2 x 2 samples", Ms(g.cpuMask), Ms(g.glMask)});
  t.Add(
      {"strokes to PNG (CPU: clipped strokes; GL: sprites and quads over all candidates, programs "
       "compiled)",
       Ms(g.cpuInk), Ms(g.glInk)});
  t.Add({"restyle 1600 x 1000 (light, MW): GL one full-screen pass over candidate lists",
         Ms(g.cpuRestyle), Ms(g.glRestyle)});
  t.Add({"restyle 1600 x 1000, the first after a refresh (GL: lists built)", Ms(g.cpuRestyle),
         Ms(g.glRestyleFirst)});
  t.Add({"restyle 1600 x 1000, GL drawing every stroke again (the path before)", Ms(g.cpuRestyle),
         Ms(g.glRestyleDraw)});
  t.Add({"orbit frame 800 x 500, coarse 0.25 facets/px, mask 1 sample/px", Ms(g.cpuOrbit),
         Ms(g.glOrbit)});
  t.Add(
      {"orbit frame 800 x 500 in the preview, --coarse cpu (the default on llvmpipe): "
       "DrawStrokes, RasterizeInk, the page uploaded",
       Ms(g.previewCpuOrbit), "-"});
  t.Add({"full-quality refresh 800 x 500, after the orbit", Ms(g.cpuSmallRefresh),
         Ms(g.glSmallRefresh)});
  t.Add({"full-quality refresh 1600 x 1000", Ms(g.cpuRefresh), Ms(g.glRefresh)});
  Emit(opt, "gl_times", "CPU beside GL, fig13 (headless EGL, renderer: " + renderer + ")", t);
}

void Timings(const Options& opt, const std::string& renderer) {
  scene::Scene scene = scene::LoadScene(std::string(PENRELIEF_SOURCE_DIR) + "/scenes/fig13.toml");
  scene.view.widthPx = 1600;
  scene.view.heightPx = 1000;
  const scene::DrawingJob cpu = scene::BuildDrawingJob(scene);
  GlTimes times;
  lines::StyleParams other = scene.style;
  other.lightAzimuthDeg = 120;
  other.maxWidthPt = 2.5;
  scene::Scene small = scene;
  small.view.widthPx = 800;
  small.view.heightPx = 500;
  render_gl::PreviewModel model(scene);
  render_gl::PreviewModel smallModel(small);
  const GlCase c{scene, cpu, other, small, model, smallModel};
  for (int k = 0; k < opt.runs; ++k) {
    Timer t;
    mesh::DepthRaster d = TimeMaskAndInk(c, t, times);
    TimeRestyle(c, k, std::move(d), t, times);
    const terrain::ViewParams v = TimeOrbit(c, k, t, times);
    TimeRefresh(c, v, t, times);
  }
  EmitGlTimes(opt, renderer, times);
}

}  // namespace

void BenchGl(const Options& opt) {
  std::unique_ptr<gl::Context> ctx = gl::CreateHeadless();
  Agreement(opt);
  Timings(opt, ctx->Renderer());
}

}  // namespace penrelief::bench
