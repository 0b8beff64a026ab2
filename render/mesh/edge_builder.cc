#include "render/mesh/edge_builder.h"

#include <utility>

namespace penrelief::mesh {

uint32_t EdgeBuilder::CloseOpen(uint32_t from, uint32_t to) {
  uint32_t* link = &head_[from];
  while (*link != kNil && pool_[*link].to != to) link = &pool_[*link].next;
  if (*link == kNil) return kNil;
  const uint32_t i = *link;
  *link = pool_[i].next;
  pool_[i].next = free_;
  free_ = i;
  return pool_[i].edge;
}

void EdgeBuilder::AddOpen(uint32_t from, uint32_t to, uint32_t edge) {
  const Open open{to, edge, head_[from]};
  if (free_ != kNil) {
    head_[from] = free_;
    free_ = pool_[free_].next;
    pool_[head_[from]] = open;
  } else {
    head_[from] = static_cast<uint32_t>(pool_.size());
    pool_.push_back(open);
  }
}

void EdgeBuilder::AddFacets(const Facets& facets, size_t first, size_t end, size_t vertices) {
  if (head_.size() < vertices) head_.resize(vertices, kNil);
  for (size_t f = first; f < end; ++f) {
    const auto& t = facets[f];
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[k == 2 ? 0 : k + 1];
      // The twin runs b -> a; found, it closes its edge with this facet.
      const uint32_t twin = CloseOpen(b, a);
      if (twin != kNil) {
        edges_[twin].f[1] = static_cast<uint32_t>(f);
        continue;
      }
      AddOpen(a, b, static_cast<uint32_t>(edges_.size()));
      edges_.push_back({{a, b}, {static_cast<uint32_t>(f), kNoFacet}});
    }
  }
}

void EdgeBuilder::Append(EdgeBuilder&& later, uint32_t facetOffset) {
  if (head_.size() < later.head_.size()) head_.resize(later.head_.size(), kNil);
  later.head_ = {};
  later.pool_ = {};
  edges_.reserve(edges_.size() + later.edges_.size());
  for (MeshEdge e : later.edges_) {
    e.f[0] += facetOffset;
    if (e.f[1] != kNoFacet) {
      e.f[1] += facetOffset;
    } else {
      // Open there: its twin may be open here, from a facet before `later`'s.
      const uint32_t twin = CloseOpen(e.v[1], e.v[0]);
      if (twin != kNil) {
        edges_[twin].f[1] = e.f[0];
        continue;
      }
      AddOpen(e.v[0], e.v[1], static_cast<uint32_t>(edges_.size()));
    }
    edges_.push_back(e);
  }
  later.edges_ = {};
}

BigVector<MeshEdge> EdgeBuilder::Take() {
  head_ = {};
  pool_ = {};
  free_ = kNil;
  return std::move(edges_);
}

}  // namespace penrelief::mesh
