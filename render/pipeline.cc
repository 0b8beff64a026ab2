#include "render/pipeline.h"

#include "core/timer.h"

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

}  // namespace penrelief
