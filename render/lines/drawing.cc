#include "render/lines/drawing.h"

#include <algorithm>
#include <future>

#include "core/timer.h"
#include "render/mesh/raster.h"

namespace penrelief::lines {

namespace {

// Form lines and silhouettes on the surface (candidates), before any mask.
StrokeDrawing DrawCandidates(const mesh::SurfaceMesh& mesh, const terrain::Camera& camera,
                             const StyleParams& sceneStyle) {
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
  return d;
}

void ClipDrawing(StrokeDrawing& d, const terrain::Camera& camera, const VisibilityMask& mask) {
  Timer timer;
  d.visible = ClipToVisible(d.candidates, mask, camera, &d.clip);
  d.times.visibility = timer.Lap();
}

}  // namespace

StrokeDrawing DrawStrokes(const mesh::SurfaceMesh& mesh, const terrain::Camera& camera,
                          const StyleParams& style, const MaskParams& maskParams) {
  if (mesh.Empty()) return DrawCandidates(mesh, camera, style);
  // The depth raster is made beside the strokes, on its own thread where one
  // starts (else at get()): both only read the mesh, and their arrays then
  // share the peak.
  Timer timer;
  std::future<mesh::DepthRaster> raster =
      std::async(std::launch::async | std::launch::deferred,
                 [&] { return mesh::RasterizeDepth(mesh, camera, maskParams.supersample); });
  StrokeDrawing d = DrawCandidates(mesh, camera, style);
  VisibilityMask mask(raster.get(), camera, maskParams.depthTolerance);
  d.times.mask = std::max(0.0, timer.Lap() - d.times.formLines - d.times.silhouettes);
  ClipDrawing(d, camera, mask);
  return d;
}

StrokeDrawing DrawStrokes(const mesh::SurfaceMesh& mesh, const terrain::Camera& camera,
                          const StyleParams& style, const VisibilityMask& mask) {
  StrokeDrawing d = DrawCandidates(mesh, camera, style);
  if (!mesh.Empty()) ClipDrawing(d, camera, mask);
  return d;
}

}  // namespace penrelief::lines
