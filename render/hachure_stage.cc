#include "render/hachure_stage.h"

#include <algorithm>

#include "core/timer.h"
#include "render/pipeline.h"
#include "render/raster.h"

namespace penrelief {

double PenFacetsPerPixel(double mmPerPx, double penWidthMm) {
  double r = mmPerPx / penWidthMm;
  return std::clamp(r * r, 0.05, 16.0);
}

StrokeDrawing DrawHachureStrokes(const BSplineSurface& surface, const SurfaceMesh& mesh,
                                 const Camera& camera, const StyleParams& style,
                                 const HachureParams& params, const MaskParams& maskParams) {
  StrokeDrawing d;
  d.candidates.pageWidthMm = d.visible.pageWidthMm = camera.pageWidthMm();
  d.candidates.pageHeightMm = d.visible.pageHeightMm = camera.pageHeightMm();
  if (mesh.Empty()) return d;

  Timer timer;
  DepthRaster raster = RasterizeDepth(mesh, camera, maskParams.supersample);
  VisibilityMask mask(raster, camera, maskParams.depthTolerance);
  d.times.mask = timer.Lap();

  BigVector<glm::vec3> normals = FacetNormals(mesh);
  // Facing as the camera sees it (parallel rays in an orthographic view).
  BigVector<uint8_t> facing(mesh.FacetCount());
  for (size_t f = 0; f < facing.size(); ++f) {
    const auto& t = mesh.triangles[f];
    glm::dvec3 c = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    facing[f] = glm::dot(glm::dvec3(normals[f]), camera.ToEye(c)) > 0.0 ? 1 : 0;
  }
  ExtractSilhouettes(mesh, facing, style, d.candidates);
  d.times.silhouettes = timer.Lap();
  d.visible = ClipToVisible(d.candidates, mask, camera, &d.clip);
  d.times.visibility = timer.Lap();

  StrokeSet h = TraceHachures(surface, camera, raster, mask, style, params, &d.hachures);
  d.times.formLines = timer.Lap();
  // The fall lines are traced visible; they join both sets as form lines.
  for (StrokeSet* dst : {&d.candidates, &d.visible})
    for (const StrokeSet::Stroke& s : h.strokes) {
      StrokeSet::Stroke t = s;
      t.first = static_cast<uint32_t>(dst->world.size());
      dst->strokes.push_back(t);
      dst->world.insert(dst->world.end(), h.world.begin() + s.first,
                        h.world.begin() + s.first + s.count);
      dst->widthPt.insert(dst->widthPt.end(), h.widthPt.begin() + s.first,
                          h.widthPt.begin() + s.first + s.count);
      if (dst == &d.visible)
        dst->page.insert(dst->page.end(), h.page.begin() + s.first,
                         h.page.begin() + s.first + s.count);
    }
  d.formLines.drawnEdges = d.hachures.lines;
  return d;
}

Image TargetTone(const BSplineSurface& surface, const SurfaceMesh& mesh, const Camera& camera,
                 const StyleParams& style, const HachureParams& params, const MaskParams& mask) {
  DepthRaster raster = RasterizeDepth(mesh, camera, mask.supersample);
  return ToneImage(surface, camera, raster, style, params);
}

}  // namespace penrelief
