#include "render/scene/pipeline.h"

#include "core/timer.h"
#include "render/lines/hachure_stage.h"

namespace penrelief::scene {

MeshJob BuildMeshJob(const Scene& scene) {
  Timer timer;
  terrain::Dem dem = terrain::Dem::Open(scene.dem);
  double openSeconds = timer.Lap();
  MeshJob job = BuildMeshJob(scene, dem);
  job.times.ingest += openSeconds;
  return job;
}

MeshJob BuildMeshJob(const Scene& scene, const terrain::Dem& dem) {
  terrain::ViewParams view = ResolveView(scene.view, scene.placement, dem);
  terrain::Camera camera(view, terrain::LocalOriginFor(view));
  MeshJob job{dem.info(), camera, terrain::BuildTerrain(dem, camera, scene.grid), {}, {}, {}, {}};
  job.times.ingest = job.terrain.ingestSeconds;
  job.times.surface = job.terrain.surfaceSeconds;
  job.warnings = dem.info().warnings;
  job.warnings.insert(job.warnings.end(), job.terrain.warnings.begin(), job.terrain.warnings.end());
  if (job.terrain.surface) {
    mesh::TessellationParams tess = scene.tessellation;
    if (scene.hachures.method == lines::DrawMethod::Hachures && !scene.facetsPerPixelGiven)
      tess.facetsPerPixel = lines::PenFacetsPerPixel(camera.mmPerPx(), scene.hachures.penWidthMm);
    job.mesh = mesh::Tessellate(*job.terrain.surface, camera, tess, &job.tessellation);
    mesh::CutOutside(job.mesh, job.terrain);
    mesh::MarkDataEdge(job.mesh, job.terrain);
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

DrawingJob AssembleDrawingJob(const Scene& scene, MeshJob mesh, lines::StrokeDrawing drawing) {
  const bool hachures =
      scene.hachures.method == lines::DrawMethod::Hachures && mesh.terrain.surface;
  std::vector<std::string> warnings = mesh.warnings;
  if (!hachures && scene.style.minWidthPt > scene.style.maxWidthPt)
    warnings.push_back("style.min_width_pt is above style.max_width_pt: no form lines are drawn");
  if (scene.hachures.method == lines::DrawMethod::Drainage && scene.hachures.skeleton.enabled)
    warnings.push_back(
        "style.skeleton draws with style.method = \"hachures\" only; the paper's method has no "
        "skeletal lines");
  if (scene.hachures.method == lines::DrawMethod::Drainage && scene.hachures.rivers.enabled)
    warnings.push_back(
        "style.rivers draws with style.method = \"hachures\" only; the paper's method has no "
        "rivers");
  return {std::move(mesh), std::move(drawing), std::move(warnings)};
}

DrawingJob BuildDrawingJob(const Scene& scene) {
  MeshJob mesh = BuildMeshJob(scene);
  const bool hachures =
      scene.hachures.method == lines::DrawMethod::Hachures && mesh.terrain.surface;
  lines::StrokeDrawing drawing =
      hachures ? lines::DrawHachureStrokes(*mesh.terrain.surface, mesh.mesh, mesh.camera,
                                           scene.style, scene.hachures, scene.mask,
                                           lines::ExistsIn(mesh.terrain, mesh.camera.originXY()))
               : lines::DrawStrokes(mesh.mesh, mesh.camera, scene.style, scene.mask);
  return AssembleDrawingJob(scene, std::move(mesh), std::move(drawing));
}

}  // namespace penrelief::scene
