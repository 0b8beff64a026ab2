#include "render/mesh/tessellate.h"

#include <type_traits>

#include "core/parallel.h"
#include "core/timer.h"
#include "render/mesh/block_layout.h"
#include "render/mesh/edge_builder.h"
#include "render/mesh/facet_cull.h"
#include "render/mesh/mesh_builder.h"
#include "render/mesh/tessellate_plan.h"

namespace penrelief::mesh {
namespace {

int Threads(const TessellationParams& p) {
  return p.threads > 0 ? p.threads : StageThreads();
}

// The paper's connectivity: Delaunay on the ground over every sample, which
// also bridges the gaps left by culled patches; facets wider than a patch go.
BigVector<MeshEdge> ConnectDelaunay(SurfaceMesh& mesh, FacetCull& cull, TessellationStats& stats) {
  cull.CodeVertices(mesh, 0, mesh.positions.size());
  BigVector<std::array<uint32_t, 3>> tris = DelaunayTriangulateXY(mesh.positions);
  for (const auto& t : tris) {
    glm::dvec2 lo = glm::min(mesh.uvs[t[0]], glm::min(mesh.uvs[t[1]], mesh.uvs[t[2]]));
    glm::dvec2 hi = glm::max(mesh.uvs[t[0]], glm::max(mesh.uvs[t[1]], mesh.uvs[t[2]]));
    if (hi.x - lo.x <= 1.0 && hi.y - lo.y <= 1.0) mesh.triangles.push_back(t);
  }
  cull.From(mesh.triangles, 0, stats);
  EdgeBuilder edges;
  edges.AddFacets(mesh.triangles, 0, mesh.triangles.size(), mesh.positions.size());
  return edges.Take();
}

// Vertices that no kept facet uses go (`used` marks the others, when known),
// and sampling's reserve for every facet planned is given back, two arrays
// on each of two threads.
void Finish(SurfaceMesh& mesh, const BigVector<uint8_t>* used) {
  DropUnusedVertices(mesh, used);
  BothOf(
      ThreadsFor(mesh.positions.size()),
      [&] {
        mesh.positions.shrink_to_fit();
        mesh.triangles.shrink_to_fit();
      },
      [&] {
        mesh.normals.shrink_to_fit();
        mesh.uvs.shrink_to_fit();
      });
}

}  // namespace

SurfaceMesh Tessellate(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                       const TessellationParams& params, TessellationStats* statsOut) {
  Timer timer;
  TessellationStats stats;
  SurfaceMesh mesh;
  mesh.originXY = camera.originXY();
  const bool grid = params.topology == Topology::Grid;
  BigVector<uint8_t> used;  // the vertices kept facets use, marked by Connect
  // 1. Measure each patch, mark what nearer terrain hides, then plan.
  PatchPlans pp = MeasureAndPlan(surface, camera, params, params.farBlocks && grid, stats);
  // 2 and 3. Blocks of patches planned as one, and the shared edges' counts.
  BlockLayout layout = LayOutBlocks(surface, camera, params, pp, stats);
  {
    auto release = [](auto& v) { std::decay_t<decltype(v)>().swap(v); };
    release(pp.plans);
    release(pp.inFar);
    release(pp.far);
    BlockMesher mesher(surface, layout, params.jitter, Threads(params), mesh);
    // 4. Sample the surface: nodes and edge points once each, then block interiors.
    mesher.Sample();
    stats.verticesSampled = mesh.positions.size();
    stats.tessellationSeconds = timer.Lap();
    // 5. Connect, dropping (block by block, so they never pile up) facets
    // wholly outside one frustum plane and facets the occluder hides.
    FacetCull cull(camera, params.dropHiddenFacets ? &pp.occluder : nullptr, Threads(params));
    mesh.edges = grid ? mesher.Connect(cull, stats) : ConnectDelaunay(mesh, cull, stats);
    if (grid) used = mesher.TakeUsed();
  }
  // Planning and sampling are done: free their structures before the edges are built.
  layout = {};
  pp = {};
  Finish(mesh, grid ? &used : nullptr);
  stats.topologySeconds = timer.Lap();
  if (statsOut) *statsOut = stats;
  return mesh;
}

}  // namespace penrelief::mesh
