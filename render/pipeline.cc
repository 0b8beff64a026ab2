#include "render/pipeline.h"

#include "core/timer.h"
#include "render/raster.h"

namespace penrelief {

MeshJob BuildMeshJob(const Scene& scene) {
  Timer timer;
  Dem dem = Dem::Open(scene.dem);
  double openSeconds = timer.Lap();
  Camera camera(scene.view, LocalOriginFor(scene.view));
  MeshJob job{dem.info(), camera, BuildTerrain(dem, camera, scene.grid), {}, {}, {}, {}};
  job.times.ingest = openSeconds + job.terrain.ingestSeconds;
  job.times.surface = job.terrain.surfaceSeconds;
  job.warnings = job.terrain.warnings;
  if (job.terrain.surface) {
    job.mesh = Tessellate(*job.terrain.surface, camera, scene.tessellation, &job.tessellation);
    job.times.tessellation = job.tessellation.tessellationSeconds;
    job.times.topology = job.tessellation.topologySeconds;
    if (job.tessellation.patchesCapped > 0)
      job.warnings.push_back(std::to_string(job.tessellation.patchesCapped) +
                             " patches would need more than tessellation.max_subdivisions "
                             "per side; their facets are larger than asked");
  } else {
    job.mesh.originXY = camera.originXY();
  }
  return job;
}

DrawingJob DrawMesh(MeshJob meshJob, const Scene& scene) {
  DrawingJob job{std::move(meshJob), {}, {}, {}, {}, {}, {}};
  job.warnings = job.mesh.warnings;
  const SurfaceMesh& mesh = job.mesh.mesh;
  const Camera& camera = job.mesh.camera;
  job.candidates.pageWidthMm = job.visible.pageWidthMm = camera.pageWidthMm();
  job.candidates.pageHeightMm = job.visible.pageHeightMm = camera.pageHeightMm();
  if (mesh.Empty()) return job;

  Timer timer;
  VisibilityMask mask(RasterizeDepth(mesh, camera, scene.mask.supersample), camera,
                      scene.mask.depthTolerance);
  job.times.mask = timer.Lap();

  BigVector<glm::vec3> normals = FacetNormals(mesh);
  {
    VertexAdjacency adjacency = BuildVertexAdjacency(mesh);
    ExtractFormLines(mesh, adjacency, normals, scene.style, job.candidates, &job.formLines);
  }
  job.times.formLines = timer.Lap();
  ExtractSilhouettes(mesh, FacetFacing(mesh, normals, camera.eye()), scene.style, job.candidates);
  job.times.silhouettes = timer.Lap();

  StrokeSet visible = ClipToVisible(job.candidates, mask, camera, &job.clip);
  visible.pageWidthMm = camera.pageWidthMm();
  visible.pageHeightMm = camera.pageHeightMm();
  job.visible = std::move(visible);
  job.times.visibility = timer.Lap();
  return job;
}

DrawingJob BuildDrawingJob(const Scene& scene) {
  return DrawMesh(BuildMeshJob(scene), scene);
}

}  // namespace penrelief
