#include "render/pipeline.h"

#include "core/timer.h"
#include "render/hachure_stage.h"
#include "render/raster.h"

namespace penrelief {

MeshJob BuildMeshJob(const Scene& scene) {
  Timer timer;
  Dem dem = Dem::Open(scene.dem);
  double openSeconds = timer.Lap();
  MeshJob job = BuildMeshJob(scene, dem);
  job.times.ingest += openSeconds;
  return job;
}

MeshJob BuildMeshJob(const Scene& scene, const Dem& dem) {
  ViewParams view = ResolveView(scene.view, scene.placement, dem);
  Camera camera(view, LocalOriginFor(view));
  MeshJob job{dem.info(), camera, BuildTerrain(dem, camera, scene.grid), {}, {}, {}, {}};
  job.times.ingest = job.terrain.ingestSeconds;
  job.times.surface = job.terrain.surfaceSeconds;
  job.warnings = dem.info().warnings;
  job.warnings.insert(job.warnings.end(), job.terrain.warnings.begin(), job.terrain.warnings.end());
  if (job.terrain.surface) {
    TessellationParams tess = scene.tessellation;
    if (scene.hachures.method == DrawMethod::Hachures && !scene.facetsPerPixelGiven)
      tess.facetsPerPixel = PenFacetsPerPixel(camera.mmPerPx(), scene.hachures.penWidthMm);
    job.mesh = Tessellate(*job.terrain.surface, camera, tess, &job.tessellation);
    CutOutside(job.mesh, job.terrain);
    MarkDataEdge(job.mesh, job.terrain);
    job.times.tessellation = job.tessellation.tessellationSeconds;
    job.times.topology = job.tessellation.topologySeconds;
    if (job.mesh.Empty()) job.warnings.push_back("the view sees no terrain; the drawing is empty");
    if (job.tessellation.budgetFacets > 0)
      job.warnings.push_back("the tessellation asked for " +
                             std::to_string(job.tessellation.plannedFacets) +
                             " facets, more than 4 times tessellation.facets_per_pixel for the "
                             "image's pixels; coarsened to about " +
                             std::to_string(job.tessellation.budgetFacets) +
                             " (check the DEM for spikes: dem.drop_spikes)");
    if (job.tessellation.patchesCapped > 0)
      job.warnings.push_back(std::to_string(job.tessellation.patchesCapped) +
                             " patches would need more than tessellation.max_subdivisions "
                             "per side; their facets are larger than asked");
  } else {
    job.mesh.originXY = camera.originXY();
  }
  return job;
}

StrokeDrawing DrawStrokes(const SurfaceMesh& mesh, const Camera& camera, const StyleParams& style,
                          const MaskParams& maskParams) {
  if (mesh.Empty()) return DrawStrokes(mesh, camera, style, VisibilityMask({}, camera, 0.0));
  Timer timer;
  VisibilityMask mask(RasterizeDepth(mesh, camera, maskParams.supersample), camera,
                      maskParams.depthTolerance);
  double maskSeconds = timer.Lap();
  StrokeDrawing d = DrawStrokes(mesh, camera, style, mask);
  d.times.mask = maskSeconds;
  return d;
}

StrokeDrawing DrawStrokes(const SurfaceMesh& mesh, const Camera& camera, const StyleParams& style,
                          const VisibilityMask& mask) {
  StrokeDrawing d;
  d.candidates.pageWidthMm = d.visible.pageWidthMm = camera.pageWidthMm();
  d.candidates.pageHeightMm = d.visible.pageHeightMm = camera.pageHeightMm();
  if (mesh.Empty()) return d;

  Timer timer;
  BigVector<glm::vec3> normals = FacetNormals(mesh);
  {
    VertexAdjacency adjacency = BuildVertexAdjacency(mesh);
    ExtractFormLines(mesh, adjacency, normals, style, d.candidates, &d.formLines);
  }
  d.times.formLines = timer.Lap();
  ExtractSilhouettes(mesh, FacetFacing(mesh, normals, camera.eye()), style, d.candidates);
  d.times.silhouettes = timer.Lap();

  d.visible = ClipToVisible(d.candidates, mask, camera, &d.clip);
  d.times.visibility = timer.Lap();
  return d;
}

DrawingJob AssembleDrawingJob(const Scene& scene, MeshJob mesh, StrokeDrawing drawing) {
  const bool hachures = scene.hachures.method == DrawMethod::Hachures && mesh.terrain.surface;
  std::vector<std::string> warnings = mesh.warnings;
  if (!hachures && scene.style.minWidthPt > scene.style.maxWidthPt)
    warnings.push_back("style.min_width_pt is above style.max_width_pt: no form lines are drawn");
  if (scene.hachures.method == DrawMethod::Drainage && scene.hachures.skeleton.enabled)
    warnings.push_back(
        "style.skeleton draws with style.method = \"hachures\" only; the paper's method has no "
        "skeletal lines");
  return {std::move(mesh), std::move(drawing), std::move(warnings)};
}

DrawingJob BuildDrawingJob(const Scene& scene) {
  MeshJob mesh = BuildMeshJob(scene);
  const bool hachures = scene.hachures.method == DrawMethod::Hachures && mesh.terrain.surface;
  StrokeDrawing drawing = hachures
                              ? DrawHachureStrokes(*mesh.terrain.surface, mesh.mesh, mesh.camera,
                                                   scene.style, scene.hachures, scene.mask,
                                                   ExistsIn(mesh.terrain, mesh.camera.originXY()))
                              : DrawStrokes(mesh.mesh, mesh.camera, scene.style, scene.mask);
  return AssembleDrawingJob(scene, std::move(mesh), std::move(drawing));
}

}  // namespace penrelief
