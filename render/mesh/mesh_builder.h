// Steps 4 and 5 of Tessellate: sampling a block layout on the surface (nodes
// and edge points once each, shared by the blocks on both sides, then each
// block's interior) and connecting each block into facets, dropping those
// wholly outside the frustum or hidden by the occluder as it goes.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/big_vector.h"
#include "render/mesh/block_layout.h"
#include "render/mesh/occluder.h"
#include "render/mesh/surface_mesh.h"

namespace penrelief::mesh {

// Appends vertices and facets to a mesh.
class MeshBuilder {
 public:
  explicit MeshBuilder(SurfaceMesh& mesh) : mesh_(mesh) {}

  uint32_t Add(const terrain::SurfacePoint& sp, double u, double v);
  // Moves vertex `id` to a new surface point.
  void Set(uint32_t id, const terrain::SurfacePoint& sp, double u, double v);
  // Emits a facet counter-clockwise seen from above.
  void Tri(uint32_t a, uint32_t b, uint32_t c);
  // Splits the quad a b c d (cyclic order) into two facets (see mesh_builder.cc).
  void Quad(uint32_t a, uint32_t b, uint32_t c, uint32_t d, int parity);
  // Triangulates the strip between a patch edge (outer, its points in order)
  // and the facing row of interior points (inner, in the same direction),
  // merging the two rows by their coordinate along the edge (`axis` 0: u, 1: v).
  void Zip(std::span<const uint32_t> outer, std::span<const uint32_t> inner, int axis, int parity);
  // True when the facets from `first` on cover the patch outline (its four
  // sides, each from its low to its high end) exactly once on the ground.
  bool TilesOutline(size_t first, std::span<const uint32_t> south, std::span<const uint32_t> east,
                    std::span<const uint32_t> north, std::span<const uint32_t> west) const;

 private:
  // Twice the signed area of triangle a b c on the ground plane.
  double GroundArea(uint32_t a, uint32_t b, uint32_t c) const;
  // Cosine of the angle between the normals of facets p and q.
  double FoldCosine(uint32_t p0, uint32_t p1, uint32_t p2, uint32_t q0, uint32_t q1,
                    uint32_t q2) const;

  SurfaceMesh& mesh_;
};

// Drops facets wholly outside one frustum plane and, given an occluder,
// facets it hides (it lies under the surface, so the surface hides them too:
// the depth mask is the same without them).
class FacetCull {
 public:
  FacetCull(const terrain::Camera& camera, const OccluderBlocks* occluder);
  // Culls mesh.triangles from `first` on, counting what goes into `stats`.
  void From(SurfaceMesh& mesh, size_t first, TessellationStats& stats) const;

 private:
  uint8_t Outcode(const glm::dvec3& p) const;
  bool Hidden(const SurfaceMesh& mesh, const std::array<uint32_t, 3>& t) const;

  const terrain::Camera& camera_;
  const std::array<terrain::Plane, 5> planes_;
  const terrain::Camera halfCam_;
  const OccluderBlocks* occluder_;
};

// Samples and connects the blocks of a layout into `mesh`.
class BlockMesher {
 public:
  BlockMesher(const terrain::BSplineSurface& surface, const BlockLayout& layout, double jitter,
              SurfaceMesh& mesh);

  // Step 4: every block's side points and interior samples.
  void Sample();
  // Step 5, block by block, so culled facets never pile up.
  void Connect(const FacetCull& cull, TessellationStats& stats);

 private:
  // A block's sides (south, north, west, east), each from its start in
  // sides_ to the next side's, and its first interior point.
  struct BlockVertices {
    uint32_t side[5] = {};
    uint32_t interiorFirst = 0;
  };

  uint32_t NodeId(int a, int b);
  uint32_t EdgePoints(int axis, int a, int b);
  uint32_t Side(const Block& bk, int axis, int fixed);
  void SampleInterior(const Block& bk);
  std::span<const uint32_t> SideOf(const BlockVertices& bv, int k) const;
  void ConnectBlock(size_t bi, TessellationStats& stats);
  void Fan(const Block& bk, std::span<const uint32_t> south, std::span<const uint32_t> north,
           std::span<const uint32_t> west, std::span<const uint32_t> east);
  void ConnectInterior(const Block& bk, const BlockVertices& bv);

  const terrain::BSplineSurface& surface_;
  const BlockLayout& layout_;
  const double jitter_;
  SurfaceMesh& mesh_;
  MeshBuilder builder_;
  BigVector<uint32_t> nodeId_, uEdgeFirst_, vEdgeFirst_;
  BigVector<uint32_t> sides_;
  std::vector<BlockVertices> vertices_;
  std::vector<uint32_t> row_, ringPts_;
  std::vector<double> us_, vs_;
  std::vector<terrain::SurfacePoint> grid_;
};

}  // namespace penrelief::mesh
