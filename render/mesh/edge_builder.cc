#include "render/mesh/edge_builder.h"

#include <utility>

namespace penrelief::mesh {

void EdgeBuilder::AddFacets(const SurfaceMesh& mesh, size_t first, size_t end) {
  if (head_.size() < mesh.positions.size()) head_.resize(mesh.positions.size(), kNil);
  for (size_t f = first; f < end; ++f) {
    const auto& t = mesh.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[k == 2 ? 0 : k + 1];
      // The twin runs b -> a; found, it closes its edge with this facet.
      uint32_t* link = &head_[b];
      while (*link != kNil && pool_[*link].to != a) link = &pool_[*link].next;
      if (*link != kNil) {
        const uint32_t i = *link;
        edges_[pool_[i].edge].f[1] = static_cast<uint32_t>(f);
        *link = pool_[i].next;
        pool_[i].next = free_;
        free_ = i;
        continue;
      }
      const Open open{b, static_cast<uint32_t>(edges_.size()), head_[a]};
      if (free_ != kNil) {
        head_[a] = free_;
        free_ = pool_[free_].next;
        pool_[head_[a]] = open;
      } else {
        head_[a] = static_cast<uint32_t>(pool_.size());
        pool_.push_back(open);
      }
      edges_.push_back({{a, b}, {static_cast<uint32_t>(f), kNoFacet}});
    }
  }
}

BigVector<MeshEdge> EdgeBuilder::Take() {
  head_ = {};
  pool_ = {};
  free_ = kNil;
  return std::move(edges_);
}

}  // namespace penrelief::mesh
