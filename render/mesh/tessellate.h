// View-dependent tessellation of the B-spline surface (Mower 2010: facets of
// about constant screen size, "approximately 1 facet per pixel", independent
// of depth). Each knot-span patch gets its own u and v subdivision from its
// projected size and screen-space curvature; patches outside the frustum or
// behind the camera are skipped; shared patch edges take the finer side's
// count and the coarser patch zips its interior to that edge, so the TIN is
// watertight with no T-junctions.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "render/mesh/surface_mesh.h"
#include "render/terrain/bspline.h"
#include "render/terrain/camera.h"

namespace penrelief::mesh {

// How the tessellated vertices are connected into facets.
enum class Topology {
  // The tessellation's own connectivity: sub-grids per patch, their quads
  // split along the bend where the surface bends and in a checkerboard
  // elsewhere (see MeshBuilder::Quad). Measured on the Zion scene
  // (penrelief_bench --only topology) it connects 1.8M facets about ten
  // times faster than CGAL's Delaunay (0.15 s against 1.3-1.8 s) at the same
  // screen error, with diagonals near balance where plain Delaunay on
  // regular samples leans 0.081 of them north-east.
  Grid,
  // The paper's choice: CGAL's 2D Delaunay triangulation of the vertices on
  // (x, y) (Projection_traits_xy_3). On unjittered regular samples every cell
  // is co-circular and the tie-break picks the same diagonal everywhere.
  Delaunay,
};

struct TessellationParams {
  double facetsPerPixel = 1.0;  // target facets per square pixel of projected surface
  double maxErrorPx = 0.5;      // target screen-space deviation from the exact surface
  double maxEdgePx = 0.0;       // longest facet edge on screen; 0 means 3 / sqrt(facetsPerPixel)
  int maxSubdivisions = 512;    // cap on one patch's subdivisions per side
  // Samples move by up to this fraction of a step (deterministically), so
  // facet edges point every way rather than along 8 grid directions, which
  // steepest-descent drainage would otherwise snap to. 0 gives regular grids.
  double jitter = 0.3;
  // Patches that nearer terrain hides get only the error bound, like
  // back-facing ones (see MarkOccluded in tessellate_plan.cc).
  bool occlusionCulling = true;
  // With occlusion culling, facets the occluder hides wholly are dropped from
  // the mesh (the depth mask is the same without them). False keeps them.
  bool dropHiddenFacets = true;
  // Far blocks (PlanFarBlocks in far_blocks.cc): squares of patches small
  // enough on screen to share cells are planned as one, from a bound on the
  // control net, without measuring each patch. False measures every patch.
  bool farBlocks = true;
  // Threads for planning; 0: the machine's (at most 8). The mesh is the same on any number.
  int threads = 0;
  Topology topology = Topology::Grid;
};

struct TessellationStats {
  int patches = 0;                   // knot-span patches in the surface
  int patchesCulled = 0;             // outside the frustum or behind the camera
  int patchesCapped = 0;             // would have needed more than maxSubdivisions
  int patchesOccluded = 0;           // front-facing but hidden by nearer terrain, kept coarse
  int patchesMerged = 0;             // in blocks of several patches planned as one
  int patchesFar = 0;                // of those, in far blocks (planned without measuring them)
  int patchesMeasured = 0;           // measured one by one
  size_t plannedFacets = 0;          // when over budget: what the plans asked for
  size_t budgetFacets = 0;           // when over budget: the budget they were coarsened to
  int patchesUnjittered = 0;         // jittered facets folded: redone on the regular grid
  size_t verticesSampled = 0;        // surface evaluations for the mesh
  size_t facetsCulled = 0;           // facets wholly outside the frustum, dropped
  size_t facetsHidden = 0;           // facets the conservative occluder hides, dropped
  double tessellationSeconds = 0.0;  // planning and sampling
  double topologySeconds = 0.0;      // connecting, culling, edge adjacency
};

// One patch's subdivisions along u and v; 0 when the patch is culled.
struct PatchSubdivision {
  int nu = 0;
  int nv = 0;
};

// The planning half of Tessellate: each patch's subdivisions from its
// projected size, facing, occlusion and screen-space curvature, and each
// shared edge's count (the finer side's), so a GPU tessellator can follow the
// same density and error rule. u-edge (a, b) runs from node (a, b) to
// (a + 1, b); v-edge (a, b) from node (a, b) to (a, b + 1).
struct TessellationPlan {
  int patchesU = 0, patchesV = 0;
  std::vector<PatchSubdivision> patches;  // index pv * patchesU + pu
  std::vector<int> uEdgeCount;            // index b * patchesU + a
  std::vector<int> vEdgeCount;            // index b * (patchesU + 1) + a
  size_t UEdge(int a, int b) const { return static_cast<size_t>(b) * patchesU + a; }
  size_t VEdge(int a, int b) const { return static_cast<size_t>(b) * (patchesU + 1) + a; }
};
// Fills the patch counts of `stats` (patches, culled, capped, occluded) when given.
TessellationPlan PlanTessellation(const terrain::BSplineSurface& surface,
                                  const terrain::Camera& camera, const TessellationParams& params,
                                  TessellationStats* stats = nullptr);

// Tessellates `surface` for `camera`. The mesh holds the facets that may be
// visible (wholly-outside facets are dropped) with edge adjacency built.
SurfaceMesh Tessellate(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                       const TessellationParams& params, TessellationStats* stats = nullptr);

// CGAL 2D Delaunay triangulation of points on their (x, y), facets counter-
// clockwise. Points with equal (x, y) keep only the first. (delaunay.cc, the
// one translation unit that includes CGAL.)
BigVector<std::array<uint32_t, 3>> DelaunayTriangulateXY(std::span<const glm::dvec3> points);

}  // namespace penrelief::mesh
