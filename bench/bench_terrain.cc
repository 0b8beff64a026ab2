// Terrain-model benchmarks: tessellation density and topology on the Zion scene.
#include <cstdio>
#include <filesystem>

#include "bench/bench.h"
#include "render/lines/strokes.h"
#include "render/mesh/mesh_metrics.h"
#include "render/mesh/raster.h"
#include "render/scene/pipeline.h"

namespace penrelief::bench {

namespace {

struct MeshRun {
  scene::MeshJob job;
  std::vector<double> ingest, surface, tessellation, topology, total;
};

// Runs the mesh pipeline `runs` times and keeps the last job with every run's stage times.
MeshRun RunMesh(const scene::Scene& scene, int runs) {
  MeshRun r{scene::BuildMeshJob(scene), {}, {}, {}, {}, {}};
  for (int k = 0; k < runs; ++k) {
    if (k > 0) r.job = scene::BuildMeshJob(scene);
    const scene::StageTimes& t = r.job.times;
    r.ingest.push_back(t.ingest);
    r.surface.push_back(t.surface);
    r.tessellation.push_back(t.tessellation);
    r.topology.push_back(t.topology);
    r.total.push_back(t.Total());
  }
  return r;
}

}  // namespace

void BenchTessellation(const Options& opt) {
  scene::Scene base = scene::LoadScene(opt.scene);
  base.view.widthPx = 1600;
  base.view.heightPx = 1000;
  // The errors over the facets the view sees, as `mesh --stats` gives them,
  // and the worst over every facet (hidden ones too) beside them.
  Table t({"facets/px", "vertices", "facets", "facets/covered px", "ingest ms", "surface ms",
           "tessellation ms", "topology ms", "total ms", "max seen err px", "mean seen err px",
           "max err px, all facets"});
  for (double fpp : {0.25, 0.5, 1.0, 2.0, 4.0}) {
    scene::Scene s = base;
    s.tessellation.facetsPerPixel = fpp;
    MeshRun r = RunMesh(s, opt.runs);
    const mesh::SurfaceMesh& m = r.job.mesh;
    const mesh::ViewMeasure v = mesh::MeasureMeshInView(m, &*r.job.terrain.surface, r.job.camera);
    const mesh::TessellationError all =
        mesh::MeasureTessellationError(m, *r.job.terrain.surface, r.job.camera);
    t.Add({Fixed(fpp, 2), std::to_string(m.VertexCount()), std::to_string(m.FacetCount()),
           Fixed(v.FacetsPerCoveredPixel(), 2), Ms(r.ingest), Ms(r.surface), Ms(r.tessellation),
           Ms(r.topology), Ms(r.total), Fixed(v.seenError.maxPx, 3), Fixed(v.seenError.meanPx, 4),
           Fixed(all.maxPx, 3)});
  }
  Emit(opt, "tessellation",
       "Tessellation: facets_per_pixel against time and screen error (" +
           std::filesystem::path(opt.scene).filename().string() + ", 1600 x 1000, median of " +
           std::to_string(opt.runs) + ")",
       t);
  EmitChart(opt, "tessellation", "Zion mesh: screen error against the pipeline's time");
}

void BenchTopology(const Options& opt) {
  scene::Scene base = scene::LoadScene(opt.scene);
  base.view.widthPx = 1600;
  base.view.heightPx = 1000;
  Table t({"topology", "jitter", "facets", "tessellation ms", "topology ms", "max err px",
           "mean err px", "NE share of diagonals", "drainage bias deg", "drainage rms deg",
           "drainage on 45s", "edge directions, 15 degree bins from east"});
  struct Variant {
    const char* name;
    mesh::Topology topology;
    double jitter;
  };
  for (Variant var :
       {Variant{"grid", mesh::Topology::Grid, 0.0}, Variant{"grid", mesh::Topology::Grid, 0.3},
        Variant{"delaunay", mesh::Topology::Delaunay, 0.0},
        Variant{"delaunay", mesh::Topology::Delaunay, 0.3}}) {
    scene::Scene s = base;
    s.tessellation.topology = var.topology;
    s.tessellation.jitter = var.jitter;
    MeshRun r = RunMesh(s, opt.runs);
    const mesh::SurfaceMesh& m = r.job.mesh;
    mesh::TessellationError e =
        mesh::MeasureTessellationError(m, *r.job.terrain.surface, r.job.camera);
    mesh::DrainageDirectionError d = mesh::MeasureDrainageDirections(
        m, lines::DrainageSinks(m, mesh::BuildVertexAdjacency(m), s.style.minSlope));
    mesh::DirectionHistogram h = mesh::EdgeDirectionHistogram(m);
    std::string hist;
    for (size_t c : h) hist += (hist.empty() ? "" : " ") + std::to_string(c);
    t.Add({var.name, Fixed(var.jitter, 1), std::to_string(m.FacetCount()), Ms(r.tessellation),
           Ms(r.topology), Fixed(e.maxPx, 3), Fixed(e.meanPx, 4),
           Fixed(mesh::DiagonalBalance(m), 3), Fixed(d.meanSignedDeg, 2), Fixed(d.rmsDeg, 1),
           Fixed(d.snappedShare, 3), hist});
  }
  Emit(opt, "topology",
       "Topology and sample jitter on the Zion scene (median of " + std::to_string(opt.runs) + ")",
       t);
}

}  // namespace penrelief::bench
