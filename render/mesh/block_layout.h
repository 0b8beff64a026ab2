// Steps 2 and 3 of Tessellate: the blocks that tile the live patches (far
// blocks, aligned squares of patches merged bottom-up, and single patches),
// each with its plan, and the count of every unit patch edge, which the
// blocks on both of its sides share.
#pragma once

#include <cstdint>
#include <vector>

#include "core/big_vector.h"
#include "render/mesh/tessellate_plan.h"

namespace penrelief::mesh {

// How a block without interior points connects its sides (step 5).
enum class Ring : uint8_t { Grid, Fan, ZipSouthNorth, ZipWestEast };

// Patches (pu, pv) to (pu + size - 1, pv + size - 1) tessellated as one.
struct Block {
  int pu = 0, pv = 0, size = 1;
  PatchPlan plan;
  Ring ring = Ring::Grid;
  uint8_t apex = 0;  // Fan: the corner fanned from, 0 south-west, then counter-clockwise
};

// u-edge (a, b) runs from node (a, b) to (a + 1, b); v-edge (a, b) from (a, b) to (a, b + 1).
struct BlockLayout {
  int PU = 0, PV = 0;
  std::vector<Block> blocks;
  BigVector<int> owner;       // per patch: its block, -1 where none (culled)
  BigVector<uint8_t> corner;  // per node: 1 where a block's side must hold the node
  BigVector<int> uEdgeCount;  // per unit u-edge: its steps
  BigVector<int> vEdgeCount;

  size_t UEdge(int a, int b) const { return static_cast<size_t>(b) * PU + a; }
  size_t VEdge(int a, int b) const { return static_cast<size_t>(b) * (PU + 1) + a; }
  size_t Node(int a, int b) const { return static_cast<size_t>(b) * (PU + 1) + a; }
  bool CornerAt(int a, int b) const { return corner[Node(a, b)] != 0; }
  // Points on a block's side along `axis` (0: u) at node row or column `fixed`:
  // its ends, the nodes between them it holds, and every unit edge's points.
  int SidePoints(const Block& bk, int axis, int fixed) const;
};

// Steps 2 and 3: the blocks from the patch plans (which it consumes), the
// facet budget, the shared edge counts, and how each block connects.
BlockLayout LayOutBlocks(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                         const TessellationParams& params, PatchPlans& pp,
                         TessellationStats& stats);

}  // namespace penrelief::mesh
