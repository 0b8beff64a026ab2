// Step 5's culls: facets wholly outside one frustum plane, and facets the
// conservative occluder hides (it lies under the surface, so the surface hides
// them too: the depth mask is the same without them). Each vertex is
// projected and coded once, not once per facet that uses it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/big_vector.h"
#include "render/mesh/occluder.h"
#include "render/mesh/surface_mesh.h"
#include "render/mesh/tessellate.h"

namespace penrelief::mesh {

class FacetCull {
 public:
  // `occluder`: the occluder at one sample per block; null or empty: no facet is hidden.
  FacetCull(const terrain::Camera& camera, const OccluderBlocks* occluder, int threads);
  // Codes vertices first..end - 1 of `mesh` (again when they moved), on the
  // stage's threads where there are many; a few are coded on the caller's.
  void CodeVertices(const SurfaceMesh& mesh, size_t first, size_t end);
  // Culls `facets` from `first` on, counting what goes into `stats`; safe on
  // several threads at once, each with its own facets and stats.
  void From(Facets& facets, size_t first, TessellationStats& stats) const;

 private:
  // A vertex's occluder sample (x, y) and depth; depth <= nearM: it hides nothing.
  struct Code {
    int32_t x = 0, y = 0;
    double depth = 0.0;
  };
  bool Hidden(const std::array<uint32_t, 3>& t) const;

  const terrain::Camera& camera_;
  const std::array<terrain::Plane, 5> planes_;
  const terrain::Camera halfCam_;
  const int threads_;
  // The occluder's farthest inverse depth over each sample's 3 x 3
  // neighbourhood (the one sample all round that OccluderBlocks::Hides adds).
  BigVector<float> eroded_;
  int width_ = 0, height_ = 0;
  BigVector<uint8_t> outcode_;  // per vertex: bit k set when outside frustum plane k
  BigVector<Code> code_;
};

}  // namespace penrelief::mesh
