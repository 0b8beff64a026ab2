#include "render/mesh/surface_mesh.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "core/parallel.h"

namespace penrelief::mesh {

void BuildEdges(SurfaceMesh& mesh) {
  const size_t nv = mesh.positions.size();
  const size_t nf = mesh.triangles.size();
  // Half-edge h = 3 f + k runs from triangles[f][k] to triangles[f][(k + 1) % 3].
  // Bucket half-edges by their start vertex (with their end vertex alongside),
  // then find each twin in the end vertex's bucket: vertex degrees are small,
  // so this is linear overall.
  struct Out {
    uint32_t to;
    uint32_t h;
  };
  BigVector<uint32_t> start(nv + 1, 0);
  for (const auto& t : mesh.triangles)
    for (uint32_t v : t) ++start[v + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  BigVector<uint32_t> fill(start.begin(), start.end() - 1);
  BigVector<Out> bucket(nf * 3);
  for (size_t f = 0; f < nf; ++f) {
    const auto& t = mesh.triangles[f];
    for (uint32_t k = 0; k < 3; ++k)
      bucket[fill[t[k]]++] = {t[k == 2 ? 0 : k + 1], static_cast<uint32_t>(3 * f + k)};
  }
  mesh.edges.clear();
  mesh.edges.reserve(nf * 3 / 2 + nf / 32 + 64);  // interior edges, and a few on the boundary
  for (size_t f = 0; f < nf; ++f) {
    const auto& t = mesh.triangles[f];
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[k == 2 ? 0 : k + 1];
      const uint32_t h = static_cast<uint32_t>(3 * f + k);
      uint32_t twin = kNoFacet;
      for (uint32_t i = start[b]; i < start[b + 1]; ++i)
        if (bucket[i].to == a) {
          twin = bucket[i].h;
          break;
        }
      if (twin != kNoFacet && twin < h) continue;  // recorded from the twin already
      mesh.edges.push_back(
          {{a, b}, {static_cast<uint32_t>(f), twin == kNoFacet ? kNoFacet : twin / 3}});
    }
  }
}

void DropUnusedVertices(SurfaceMesh& mesh, const BigVector<uint8_t>* used) {
  constexpr uint32_t kUnused = std::numeric_limits<uint32_t>::max();
  const size_t nv = mesh.positions.size();
  BigVector<uint32_t> remap(nv, kUnused);
  if (!used) {
    for (const auto& t : mesh.triangles)
      for (uint32_t v : t) remap[v] = 0;
  }
  uint32_t next = 0;
  for (size_t v = 0; v < nv; ++v)
    if (used ? (*used)[v] != 0 : remap[v] == 0) remap[v] = next++;
  if (next == nv) return;  // every vertex is used: nothing moves
  // Each array moved down in order, the positions on one thread, the rest on another.
  auto compact = [&](auto& array) {
    if (array.empty()) return;
    for (size_t v = 0; v < nv; ++v)
      if (remap[v] != kUnused) array[remap[v]] = array[v];
    array.resize(next);
  };
  BothOf(
      ThreadsFor(nv), [&] { compact(mesh.positions); },
      [&] {
        compact(mesh.normals);
        compact(mesh.uvs);
        compact(mesh.dataEdge);
      });
  // The renumbering, each facet and edge on its own, on the stage's threads.
  ForEachChunk(mesh.triangles.size(), ThreadsFor(mesh.triangles.size()),
               [&](size_t, size_t begin, size_t end) {
                 for (size_t f = begin; f < end; ++f)
                   for (uint32_t& v : mesh.triangles[f]) v = remap[v];
               });
  ForEachChunk(mesh.edges.size(), ThreadsFor(mesh.edges.size()),
               [&](size_t, size_t begin, size_t end) {
                 for (size_t e = begin; e < end; ++e)
                   for (uint32_t& v : mesh.edges[e].v) v = remap[v];
               });
}

namespace {

// Where half-edge a -> b is in facet f: 3 f + its place, BuildEdges' order key.
uint64_t HalfEdgeKey(const SurfaceMesh& mesh, uint32_t f, uint32_t a, uint32_t b) {
  const auto& t = mesh.triangles[f];
  uint32_t k = 0;
  while (k < 2 && !(t[k] == a && t[k == 2 ? 0 : k + 1] == b)) ++k;
  return 3 * static_cast<uint64_t>(f) + k;
}

}  // namespace

void DropFacets(SurfaceMesh& mesh, const BigVector<uint8_t>& drop) {
  BigVector<uint32_t> renumber(mesh.triangles.size(), kNoFacet);
  uint32_t kept = 0;
  for (size_t f = 0; f < mesh.triangles.size(); ++f)
    if (!drop[f]) {
      mesh.triangles[kept] = mesh.triangles[f];
      renumber[f] = kept++;
    }
  mesh.triangles.resize(kept);
  // Edges keep their order, except those whose first facet went: they now
  // start at their other facet's half-edge, the other way round.
  BigVector<MeshEdge> edges;
  edges.reserve(mesh.edges.size());
  std::vector<std::pair<uint64_t, MeshEdge>> turned;
  for (const MeshEdge& e : mesh.edges) {
    const uint32_t f0 = renumber[e.f[0]], f1 = e.f[1] == kNoFacet ? kNoFacet : renumber[e.f[1]];
    if (f0 != kNoFacet)
      edges.push_back({{e.v[0], e.v[1]}, {f0, f1}});
    else if (f1 != kNoFacet)
      turned.push_back({HalfEdgeKey(mesh, f1, e.v[1], e.v[0]), {{e.v[1], e.v[0]}, {f1, kNoFacet}}});
  }
  std::sort(turned.begin(), turned.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  mesh.edges.clear();
  mesh.edges.reserve(edges.size() + turned.size());
  size_t t = 0;
  for (const MeshEdge& e : edges) {
    const uint64_t key = HalfEdgeKey(mesh, e.f[0], e.v[0], e.v[1]);
    for (; t < turned.size() && turned[t].first < key; ++t) mesh.edges.push_back(turned[t].second);
    mesh.edges.push_back(e);
  }
  for (; t < turned.size(); ++t) mesh.edges.push_back(turned[t].second);
  DropUnusedVertices(mesh);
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
  return adj;
}

}  // namespace penrelief::mesh
