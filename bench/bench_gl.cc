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

std::string Ms(const std::vector<double>& seconds) {
  return Fixed(1e3 * Median(seconds), 1);
}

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

void Timings(const Options& opt, const std::string& renderer) {
  scene::Scene scene = scene::LoadScene(std::string(PENRELIEF_SOURCE_DIR) + "/scenes/fig13.toml");
  scene.view.widthPx = 1600;
  scene.view.heightPx = 1000;
  scene::DrawingJob cpu = scene::BuildDrawingJob(scene);
  const terrain::Camera& cam = cpu.mesh.camera;
  std::vector<double> cpuMask, glMask, cpuInk, glInk, cpuRestyle, glRestyle, glRestyleFirst,
      glRestyleDraw, cpuOrbit, glOrbit, previewCpuOrbit, cpuRefresh, glRefresh, cpuSmallRefresh,
      glSmallRefresh;
  lines::StyleParams other = scene.style;
  other.lightAzimuthDeg = 120;
  other.maxWidthPt = 2.5;
  scene::Scene small = scene;
  small.view.widthPx = 800;
  small.view.heightPx = 500;
  render_gl::PreviewModel model(scene);
  render_gl::PreviewModel smallModel(small);
  for (int k = 0; k < opt.runs; ++k) {
    Timer t;
    mesh::DepthRaster d = mesh::RasterizeDepth(cpu.mesh.mesh, cam, scene.mask.supersample);
    cpuMask.push_back(t.Lap());
    render_gl::GlDrawing g =
        render_gl::DrawStrokesGl(cpu.mesh, scene.tessellation, scene.style, scene.mask, true);
    glMask.push_back(g.gl.plan + g.gl.maskGpu + g.gl.maskRead);
    glInk.push_back(g.gl.strokesGpu + g.gl.inkRead);
    t.Lap();
    Image ink = lines::RasterizePreview(cpu.drawing.visible, cam);
    cpuInk.push_back(t.Lap());
    // Restyle: the CPU extracts, clips and inks anew; the GL path changes uniforms and draws.
    const lines::StyleParams& style = k % 2 ? scene.style : other;
    t.Lap();
    lines::StrokeDrawing restyled =
        lines::DrawStrokes(cpu.mesh.mesh, cam, style,
                           lines::VisibilityMask(std::move(d), cam, scene.mask.depthTolerance));
    Image restyledInk = lines::RasterizePreview(restyled.visible, cam);
    cpuRestyle.push_back(t.Lap());
    // The first restyle after a refresh lists each pixel's candidates; later
    // ones are one full-screen pass. Beside them, every stroke drawn again.
    auto restyleSeconds = [&](const lines::StyleParams& s) {
      t.Lap();
      model.Restyle(s);
      model.DrawPage();
      glFinish();
      return t.Lap();
    };
    const lines::StyleParams& back = k % 2 ? other : scene.style;
    glRestyleFirst.push_back(restyleSeconds(style));
    restyleSeconds(back);
    glRestyle.push_back(restyleSeconds(style));
    model.UseCandidateLists(false);
    restyleSeconds(back);
    glRestyleDraw.push_back(restyleSeconds(style));
    model.UseCandidateLists(true);
    // A coarse orbit frame at 800 x 500: the view turns by half a degree.
    terrain::ViewParams v = small.view;
    v.azimuthDeg += 0.5 * (k + 1);
    t.Lap();
    {
      terrain::Camera c(v, smallModel.camera().originXY());
      mesh::TessellationParams coarse = small.tessellation;
      coarse.facetsPerPixel = smallModel.coarseDensity();
      coarse.maxErrorPx = render_gl::kCoarseMaxErrorPx;
      mesh::SurfaceMesh m = mesh::Tessellate(smallModel.surface(), c, coarse);
      lines::MaskParams mask = small.mask;
      mask.supersample = 1;  // as the preview's coarse frames
      lines::StrokeDrawing s = lines::DrawStrokes(m, c, small.style, mask);
      Image i = lines::RasterizePreview(s.visible, c);
    }
    cpuOrbit.push_back(t.Lap());
    smallModel.MoveCoarse(v);
    smallModel.DrawPage();
    glFinish();
    glOrbit.push_back(t.Lap());
    // The same frame as the preview draws it on a software rasterizer (--coarse cpu).
    smallModel.SetCoarseOnCpu(true);
    v.azimuthDeg += 0.25;
    t.Lap();
    smallModel.MoveCoarse(v);
    smallModel.DrawPage();
    glFinish();
    previewCpuOrbit.push_back(t.Lap());
    smallModel.SetCoarseOnCpu(false);
    // The full-quality refresh after release, at 1600 x 1000.
    {
      scene::DrawingJob j = scene::BuildDrawingJob(scene);
      Image i = lines::RasterizePreview(j.drawing.visible, j.mesh.camera);
    }
    cpuRefresh.push_back(t.Lap());
    model.Refresh(scene);
    model.DrawPage();
    glFinish();
    glRefresh.push_back(t.Lap());
    // The refresh after releasing the orbit, at 800 x 500.
    {
      scene::Scene moved = small;
      moved.view = v;
      scene::DrawingJob j = scene::BuildDrawingJob(moved);
      Image i = lines::RasterizePreview(j.drawing.visible, j.mesh.camera);
      cpuSmallRefresh.push_back(t.Lap());
      smallModel.Refresh(moved);
      smallModel.DrawPage();
      glFinish();
      glSmallRefresh.push_back(t.Lap());
    }
  }
  Table t({"step (fig13)", "CPU median ms", "GL median ms"});
  t.Add({"mask 1600 x 1000, 2 x 2 samples", Ms(cpuMask), Ms(glMask)});
  t.Add(
      {"strokes to PNG (CPU: clipped strokes; GL: sprites and quads over all candidates, programs "
       "compiled)",
       Ms(cpuInk), Ms(glInk)});
  t.Add({"restyle 1600 x 1000 (light, MW): GL one full-screen pass over candidate lists",
         Ms(cpuRestyle), Ms(glRestyle)});
  t.Add({"restyle 1600 x 1000, the first after a refresh (GL: lists built)", Ms(cpuRestyle),
         Ms(glRestyleFirst)});
  t.Add({"restyle 1600 x 1000, GL drawing every stroke again (the path before)", Ms(cpuRestyle),
         Ms(glRestyleDraw)});
  t.Add({"orbit frame 800 x 500, coarse 0.25 facets/px, mask 1 sample/px", Ms(cpuOrbit),
         Ms(glOrbit)});
  t.Add(
      {"orbit frame 800 x 500 in the preview, --coarse cpu (the default on llvmpipe): "
       "DrawStrokes, RasterizeInk, the page uploaded",
       Ms(previewCpuOrbit), "-"});
  t.Add(
      {"full-quality refresh 800 x 500, after the orbit", Ms(cpuSmallRefresh), Ms(glSmallRefresh)});
  t.Add({"full-quality refresh 1600 x 1000", Ms(cpuRefresh), Ms(glRefresh)});
  Emit(opt, "gl_times", "CPU beside GL, fig13 (headless EGL, renderer: " + renderer + ")", t);
}

}  // namespace

void BenchGl(const Options& opt) {
  std::unique_ptr<gl::Context> ctx = gl::CreateHeadless();
  Agreement(opt);
  Timings(opt, ctx->Renderer());
}

}  // namespace penrelief::bench
