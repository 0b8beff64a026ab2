// The surface ends where the data ends: a mesh cut and outlined by its
// terrain model's outside nodes and the raster's edges.
#pragma once

#include "render/mesh/surface_mesh.h"
#include "render/terrain/terrain.h"

namespace penrelief::mesh {

// Drops the facets whose centre lies nearest an outside node, then unused
// vertices, keeping the edges as BuildEdges would make them: the surface ends
// where the data ends.
void CutOutside(SurfaceMesh& mesh, const terrain::TerrainModel& model);

// Fills mesh.dataEdge: vertices within about a node of an outside node or on
// a grid side at the raster's edge, so the outline is drawn where the surface
// ends because the data does (and not along a crop or the frustum).
void MarkDataEdge(SurfaceMesh& mesh, const terrain::TerrainModel& model);

}  // namespace penrelief::mesh
