// The tessellated surface as a TIN: vertices on the exact B-spline surface
// (position, exact normal, parameters), triangles, and edge-facet adjacency,
// which silhouettes and drainage read.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

#include "core/big_vector.h"

namespace penrelief::mesh {

constexpr uint32_t kNoFacet = std::numeric_limits<uint32_t>::max();

// Facets as vertex triples, counter-clockwise seen from above.
using Facets = BigVector<std::array<uint32_t, 3>>;

// An undirected edge and the facets on either side (f[1] is kNoFacet on the boundary).
struct MeshEdge {
  uint32_t v[2];
  uint32_t f[2];
};

struct SurfaceMesh {
  glm::dvec2 originXY{0.0};         // CRS position of the local frame origin
  BigVector<glm::dvec3> positions;  // world (local frame) metres, z exaggerated
  BigVector<glm::vec3> normals;     // exact unit surface normals
  BigVector<glm::dvec2> uvs;        // surface parameters
  Facets triangles;                 // counter-clockwise seen from above
  BigVector<MeshEdge> edges;        // filled by BuildEdges
  // Per vertex: 1 where the surface ends because the data does (MarkDataEdge);
  // boundary edges between two such vertices are drawn as the outline. Empty: none.
  BigVector<uint8_t> dataEdge;

  size_t VertexCount() const { return positions.size(); }
  size_t FacetCount() const { return triangles.size(); }
  bool Empty() const { return triangles.empty(); }
};

// Fills mesh.edges from mesh.triangles: each undirected edge once, ordered by
// its first half-edge, with the facets on both sides.
void BuildEdges(SurfaceMesh& mesh);

// Drops the vertices no facet uses, keeping the others in order, and renumbers
// the facets and edges. `used`, when given, marks (non-zero) the vertices the
// facets use, made as they were (Connect's), so they are not found again.
void DropUnusedVertices(SurfaceMesh& mesh, const BigVector<uint8_t>* used = nullptr);

// Keeps the facets for which keep(triangle) holds and the vertices they use, in
// order; returns how many facets went. The edges are emptied, for BuildEdges.
template <typename Keep>
size_t KeepFacets(SurfaceMesh& mesh, Keep keep) {
  size_t kept = 0;
  const size_t before = mesh.triangles.size();
  for (size_t f = 0; f < before; ++f) {
    const auto t = mesh.triangles[f];
    if (keep(t)) mesh.triangles[kept++] = t;
  }
  mesh.triangles.resize(kept);
  mesh.edges.clear();
  DropUnusedVertices(mesh);
  return before - kept;
}

// Drops the facets f with drop[f], then the vertices no facet uses, and
// keeps mesh.edges what BuildEdges makes of what is left (an edge that loses
// one of its facets is on the boundary, seen from the other), without
// rebuilding them.
void DropFacets(SurfaceMesh& mesh, const BigVector<uint8_t>& drop);

// Unnormalized facet normal (cross product of two edges), upward for counter-clockwise facets.
inline glm::dvec3 FacetCross(const SurfaceMesh& mesh, uint32_t f) {
  const auto& t = mesh.triangles[f];
  const glm::dvec3& a = mesh.positions[t[0]];
  return glm::cross(mesh.positions[t[1]] - a, mesh.positions[t[2]] - a);
}

// Vertex neighbours in compressed rows: neighbours of v are
// neighbours[offsets[v] .. offsets[v + 1]), in edge order.
struct VertexAdjacency {
  BigVector<uint32_t> offsets;
  BigVector<uint32_t> neighbours;
  BigVector<uint32_t> edgeIds;  // the MeshEdge joining v and each neighbour
};
VertexAdjacency BuildVertexAdjacency(const SurfaceMesh& mesh);

}  // namespace penrelief::mesh
