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
#include "render/mesh/edge_builder.h"
#include "render/mesh/facet_cull.h"
#include "render/mesh/surface_mesh.h"

namespace penrelief::mesh {

// Appends vertices to a mesh, and facets to its own list or to `facets`.
class MeshBuilder {
 public:
  explicit MeshBuilder(SurfaceMesh& mesh) : mesh_(mesh), facets_(&mesh.triangles) {}
  MeshBuilder(SurfaceMesh& mesh, Facets& facets) : mesh_(mesh), facets_(&facets) {}

  Facets& facets() { return *facets_; }

  // A vertex at (u, v) whose surface point Set gives later.
  uint32_t AddAt(double u, double v);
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
  Facets* facets_;
};

// Samples and connects the blocks of a layout into `mesh`.
class BlockMesher {
 public:
  BlockMesher(const terrain::BSplineSurface& surface, const BlockLayout& layout, double jitter,
              int threads, SurfaceMesh& mesh);

  // Step 4: every block's side points and interior samples.
  void Sample();
  // Step 5, block by block, so culled facets never pile up; each block's kept
  // facets go to the edges as soon as they are settled. Runs of blocks, split
  // by their samples, are connected on the stage's threads and joined in block
  // order: the facets and edges are the same on any number of threads.
  BigVector<MeshEdge> Connect(FacetCull& cull, TessellationStats& stats);
  // After Connect: which vertices its kept facets use (non-zero), for DropUnusedVertices.
  BigVector<uint8_t> TakeUsed() { return std::move(used_); }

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
  struct GridScratch {
    std::vector<double> us, vs;
    std::vector<terrain::SurfacePoint> grid;
  };
  void SampleInterior(const Block& bk, uint32_t first, GridScratch& g);
  std::span<const uint32_t> SideOf(const BlockVertices& bv, int k) const;
  // The vertices sampled before block bi's interior (all of them at the end),
  // and runs of blocks with about equal vertices, one a thread (cut[k] is
  // run k's first block, then the end).
  size_t VerticesBefore(size_t bi) const;
  std::vector<size_t> RunsOfBlocks() const;
  // One thread's run of blocks in step 5: its kept facets (numbered from 0 in
  // its builder's list), their edges and counts, and scratch; on cache lines
  // of its own (see PerThread).
  struct alignas(64) Share {
    // The first run's facets go straight into the mesh, the others' into their own lists.
    Share(SurfaceMesh& mesh, bool first) : builder(mesh, first ? mesh.triangles : own) {}
    Facets own;
    MeshBuilder builder;
    EdgeBuilder edges;
    TessellationStats stats;
    std::vector<uint32_t> row, ring;
  };
  void ConnectBlocks(size_t begin, size_t end, FacetCull& cull, Share& share);
  void ConnectBlock(size_t bi, FacetCull& cull, Share& share);
  void Fan(const Block& bk, std::span<const uint32_t> south, std::span<const uint32_t> north,
           std::span<const uint32_t> west, std::span<const uint32_t> east, Share& share);
  void ConnectInterior(const Block& bk, const BlockVertices& bv, Share& share);

  const terrain::BSplineSurface& surface_;
  const BlockLayout& layout_;
  const double jitter_;
  const int threads_;
  SurfaceMesh& mesh_;
  MeshBuilder builder_;
  BigVector<uint32_t> nodeId_, uEdgeFirst_, vEdgeFirst_;
  BigVector<uint32_t> sides_;
  BigVector<uint32_t> sidePoints_;  // vertices on block sides, evaluated after all are placed
  BigVector<uint8_t> used_;         // vertices that kept facets use, marked as blocks settle
  std::vector<BlockVertices> vertices_;
};

}  // namespace penrelief::mesh
