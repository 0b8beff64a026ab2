#include "render/surface_mesh.h"

#include <algorithm>
#include <numeric>

namespace penrelief {

void BuildEdges(SurfaceMesh& mesh) {
  const size_t nv = mesh.positions.size();
  const size_t nh = mesh.triangles.size() * 3;
  // Half-edge h = 3 f + k runs from triangles[f][k] to triangles[f][(k + 1) % 3].
  // Bucket half-edges by their start vertex, then find each twin in the end
  // vertex's bucket (vertex degrees are small, so this is linear overall).
  BigVector<uint32_t> start(nv + 1, 0);
  for (const auto& t : mesh.triangles)
    for (uint32_t v : t) ++start[v + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  BigVector<uint32_t> fill(start.begin(), start.end() - 1);
  BigVector<uint32_t> bucket(nh);
  for (size_t h = 0; h < nh; ++h)
    bucket[fill[mesh.triangles[h / 3][h % 3]]++] = static_cast<uint32_t>(h);

  auto from = [&](size_t h) { return mesh.triangles[h / 3][h % 3]; };
  auto to = [&](size_t h) { return mesh.triangles[h / 3][(h % 3 + 1) % 3]; };

  mesh.edges.clear();
  mesh.edges.reserve(nh / 2 + nv);
  for (size_t h = 0; h < nh; ++h) {
    uint32_t a = from(h), b = to(h);
    uint32_t twin = kNoFacet;
    for (uint32_t k = start[b]; k < start[b + 1]; ++k)
      if (to(bucket[k]) == a) {
        twin = bucket[k];
        break;
      }
    if (twin != kNoFacet && twin < h) continue;  // recorded from the twin already
    MeshEdge e;
    e.v[0] = a;
    e.v[1] = b;
    e.f[0] = static_cast<uint32_t>(h / 3);
    e.f[1] = twin == kNoFacet ? kNoFacet : twin / 3;
    mesh.edges.push_back(e);
  }
}

VertexAdjacency BuildVertexAdjacency(const SurfaceMesh& mesh) {
  VertexAdjacency adj;
  const size_t nv = mesh.positions.size();
  adj.offsets.assign(nv + 1, 0);
  for (const MeshEdge& e : mesh.edges) {
    ++adj.offsets[e.v[0] + 1];
    ++adj.offsets[e.v[1] + 1];
  }
  std::partial_sum(adj.offsets.begin(), adj.offsets.end(), adj.offsets.begin());
  adj.neighbours.resize(adj.offsets.back());
  adj.edgeIds.resize(adj.offsets.back());
  BigVector<uint32_t> fill(adj.offsets.begin(), adj.offsets.end() - 1);
  for (size_t i = 0; i < mesh.edges.size(); ++i) {
    const MeshEdge& e = mesh.edges[i];
    for (int s = 0; s < 2; ++s) {
      uint32_t k = fill[e.v[s]]++;
      adj.neighbours[k] = e.v[1 - s];
      adj.edgeIds[k] = static_cast<uint32_t>(i);
    }
  }
  // Ascending neighbour order makes every later tie-break deterministic.
  for (size_t v = 0; v < nv; ++v) {
    uint32_t lo = adj.offsets[v], hi = adj.offsets[v + 1];
    for (uint32_t i = lo + 1; i < hi; ++i)
      for (uint32_t j = i; j > lo && adj.neighbours[j - 1] > adj.neighbours[j]; --j) {
        std::swap(adj.neighbours[j - 1], adj.neighbours[j]);
        std::swap(adj.edgeIds[j - 1], adj.edgeIds[j]);
      }
  }
  return adj;
}

}  // namespace penrelief
