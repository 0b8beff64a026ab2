// Edge adjacency built while the tessellation settles its facets, not by a
// second pass over the finished mesh: each half-edge meets its twin among
// the half-edges still open at its end vertex (those on the sides of blocks
// not yet connected), so the open lists stay as small as the front between
// connected and unconnected blocks. The edges come as BuildEdges gives them:
// each undirected edge once, in the order of its first half-edge, with the
// facets on both sides.
#pragma once

#include <cstdint>
#include <vector>

#include "core/big_vector.h"
#include "render/mesh/surface_mesh.h"

namespace penrelief::mesh {

class EdgeBuilder {
 public:
  // Room for the edges of about `facets` facets (1.5 a facet, and some boundary).
  void Reserve(size_t facets) { edges_.reserve(facets * 3 / 2 + facets / 32 + 64); }
  // Facets first..end - 1 of `mesh`, which must come after every facet added before.
  void AddFacets(const SurfaceMesh& mesh, size_t first, size_t end);
  // The edges so far; the builder is empty after.
  BigVector<MeshEdge> Take();

 private:
  static constexpr uint32_t kNil = UINT32_MAX;
  // An open half-edge from the vertex whose list holds it, to `to`.
  struct Open {
    uint32_t to, edge, next;
  };
  BigVector<MeshEdge> edges_;
  BigVector<uint32_t> head_;  // per vertex: its first open outgoing half-edge
  std::vector<Open> pool_;
  uint32_t free_ = kNil;  // erased entries of pool_, for reuse
};

}  // namespace penrelief::mesh
