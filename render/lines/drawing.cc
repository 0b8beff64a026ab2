#include "render/lines/drawing.h"

#include "core/timer.h"
#include "render/mesh/raster.h"

namespace penrelief::lines {

StrokeDrawing DrawStrokes(const mesh::SurfaceMesh& mesh, const terrain::Camera& camera,
                          const StyleParams& style, const MaskParams& maskParams) {
  if (mesh.Empty()) return DrawStrokes(mesh, camera, style, VisibilityMask({}, camera, 0.0));
  Timer timer;
  VisibilityMask mask(mesh::RasterizeDepth(mesh, camera, maskParams.supersample), camera,
                      maskParams.depthTolerance);
  double maskSeconds = timer.Lap();
  StrokeDrawing d = DrawStrokes(mesh, camera, style, mask);
  d.times.mask = maskSeconds;
  return d;
}

StrokeDrawing DrawStrokes(const mesh::SurfaceMesh& mesh, const terrain::Camera& camera,
                          const StyleParams& sceneStyle, const VisibilityMask& mask) {
  const StyleParams style = LitFor(sceneStyle, camera);
  StrokeDrawing d;
  d.candidates.pageWidthMm = d.visible.pageWidthMm = camera.pageWidthMm();
  d.candidates.pageHeightMm = d.visible.pageHeightMm = camera.pageHeightMm();
  if (mesh.Empty()) return d;

  Timer timer;
  BigVector<glm::vec3> normals = FacetNormals(mesh);
  {
    mesh::VertexAdjacency adjacency = mesh::BuildVertexAdjacency(mesh);
    ExtractFormLines(mesh, adjacency, normals, style, d.candidates, &d.formLines);
  }
  d.times.formLines = timer.Lap();
  ExtractSilhouettes(mesh, FacetFacing(mesh, normals, camera.eye()), style, d.candidates);
  d.times.silhouettes = timer.Lap();

  d.visible = ClipToVisible(d.candidates, mask, camera, &d.clip);
  d.times.visibility = timer.Lap();
  return d;
}

}  // namespace penrelief::lines
