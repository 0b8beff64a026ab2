#include "render/gl/pipeline_gl.h"

#include "core/timer.h"
#include "render/gl/strokes_gl.h"
#include "render/gl/surface_mask.h"
#include "render/lines/stroke_io.h"

namespace penrelief::render_gl {

GlDrawing DrawStrokesGl(const scene::MeshJob& job, const mesh::TessellationParams& tessellation,
                        const lines::StyleParams& style, const lines::MaskParams& maskParams,
                        bool withInk) {
  GlDrawing out;
  const terrain::Camera& camera = job.camera;
  if (job.mesh.Empty() || !job.terrain.surface) {
    out.drawing = lines::DrawStrokes(job.mesh, camera, style, maskParams);
    if (withInk) out.ink = lines::RasterizePreview(out.drawing.visible, camera);
    return out;
  }
  Timer timer;
  GlSurface surface(*job.terrain.surface);
  std::vector<GlPatch> patches = GlPatchesFromPlan(
      mesh::PlanTessellation(*job.terrain.surface, camera, tessellation), surface.maxLevel());
  out.gl.plan = timer.Lap();
  const int ss = maskParams.supersample;
  gl::Framebuffer maskFb(camera.width() * ss, camera.height() * ss,
                         {.samples = 0, .depth = true, .color = false});
  GlMaskStats maskStats;
  surface.DrawDepth(patches, camera, maskFb, &maskStats);
  out.gl.maskGpu = maskStats.gpuSeconds;
  out.gl.glPatches = maskStats.glPatches;
  timer.Lap();
  lines::VisibilityMask mask(ReadDepthRaster(maskFb, camera, ss), camera,
                             maskParams.depthTolerance);
  out.gl.maskRead = timer.Lap();
  out.drawing = lines::DrawStrokes(job.mesh, camera, style, mask);
  out.drawing.times.mask = out.gl.plan + out.gl.maskGpu + out.gl.maskRead;
  if (withInk) {
    lines::PreviewSize size = lines::PreviewSizeFor(camera);
    InkView view{size.width, size.height, size.pxPerMm, {0.0, 0.0}};
    GlStrokes strokes;
    strokes.Upload(GlSegmentsOf(out.drawing.candidates, camera, view), view);
    gl::Framebuffer inkFb(size.width, size.height, {.samples = 0, .depth = false, .color = true});
    inkFb.Bind();
    GlStrokeStats stats;
    strokes.SetMask(maskFb);
    inkFb.Bind();
    strokes.Draw(view, true, ss, maskParams.depthTolerance, camera.nearM(), true, &stats);
    out.gl.strokesGpu = stats.gpuSeconds;
    out.gl.segments = stats.segments;
    timer.Lap();
    out.ink = InkImageFromCoverage(inkFb);
    out.gl.inkRead = timer.Lap();
  }
  return out;
}

}  // namespace penrelief::render_gl
