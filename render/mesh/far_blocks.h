// Far blocks: aligned squares of 2^k patches small enough on screen to share
// cells, planned as one from a bound on the control net without measuring
// their patches (Tessellate's far field; see PlanFarBlocks).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/big_vector.h"
#include "render/mesh/raster.h"
#include "render/mesh/tessellate_plan.h"

namespace penrelief::mesh {

// Far blocks are aligned squares of 2^k patches, kFarMinLevel <= k <=
// kMaxBlockLevel. Blocks this many patches from the grid's edge or nearer are
// left to the patches (the clamped ends bend x and y too).
constexpr int kFarMinLevel = 1;
constexpr int kFarEdgeMargin = 3;
// A far block is kept when its cells hold at least this many patches on
// average; else its quarters, planned on their own, fit the view better.
constexpr int kFarPatchesPerCell = 4;

// Whether every cell of a far block's plan keeps its facets within `limitM`
// of the surface, in z (see far_blocks.cc for the proof).
bool CellsWithin(const terrain::ControlNet& net, int pu, int pv, int s, const PatchPlan& plan,
                 double jitter, double limitM);

// Plans far blocks top-down from blocks of 2^kMaxBlockLevel patches, marking
// the patches they hold in `inFar` (one byte per patch, zeroed by the caller)
// and drawing their occluder share into `occluder` when given. The blocks
// come in the same order on any number of threads.
std::vector<FarBlock> PlanFarBlocks(const terrain::BSplineSurface& surface,
                                    const terrain::Camera& camera,
                                    const std::array<terrain::Plane, 5>& planes,
                                    const terrain::Camera& halfCam, const Budget& budget,
                                    int threads, DepthRaster* occluder, BigVector<uint8_t>& inFar);

}  // namespace penrelief::mesh
