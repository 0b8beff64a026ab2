// Edge adjacency built while the tessellation settles its facets, not by a
// second pass over the finished mesh: each half-edge meets its twin among
// the half-edges still open at its end vertex (those on the sides of blocks
// not yet connected), so the open lists stay as small as the front between
// connected and unconnected blocks. The edges come as BuildEdges gives them:
// each undirected edge once, in the order of its first half-edge, with the
// facets on both sides. Builders of consecutive facet lists, each on its own
// thread, are joined by Append into what one builder over the whole list gives.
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
  // Facets first..end - 1 of `facets` (over `vertices` vertices), which must
  // come after every facet added before.
  void AddFacets(const Facets& facets, size_t first, size_t end, size_t vertices);
  // The edges of `later`, a builder of the facets that follow this one's
  // (numbered from 0 there, from `facetOffset` here), as if this builder had
  // added them: an edge open in both closes here. Exact where each edge joins
  // at most two facets, wound alike, as the tessellation's do.
  void Append(EdgeBuilder&& later, uint32_t facetOffset);
  // The edges so far; the builder is empty after.
  BigVector<MeshEdge> Take();

 private:
  static constexpr uint32_t kNil = UINT32_MAX;
  // An open half-edge from the vertex whose list holds it, to `to`.
  struct Open {
    uint32_t to, edge, next;
  };
  // The open half-edge from `from` to `to`, unlinked, or kNil: its edge's index then.
  uint32_t CloseOpen(uint32_t from, uint32_t to);
  void AddOpen(uint32_t from, uint32_t to, uint32_t edge);

  BigVector<MeshEdge> edges_;
  BigVector<uint32_t> head_;  // per vertex: its first open outgoing half-edge
  std::vector<Open> pool_;
  uint32_t free_ = kNil;  // erased entries of pool_, for reuse
};

}  // namespace penrelief::mesh
