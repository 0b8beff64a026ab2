// From an opened DEM and a view to the terrain model: choose the control grid
// the view needs, resample onto it, fill voids, check the viewpoint, and build
// the B-spline surface.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "render/terrain/bspline.h"
#include "render/terrain/camera.h"
#include "render/terrain/control_grid.h"
#include "render/terrain/dem.h"
#include "render/terrain/geometry.h"

namespace penrelief::terrain {

struct GridParams {
  // The control grid's spacing (the paper: 50 m); with levels > 1 the finest
  // one, raised by powers of two while it is under half the DEM's resolution.
  double spacingM = 50.0;
  // grid.levels: spacings spacingM * 2^k for k < levels, graded by distance
  // from the eye (graded_grid.h); 1 is one uniform spacing.
  int levels = 6;
  // grid.node_px: a node spacing spans about this many pixels where the view
  // is nearest it (raised when the nodes would exceed maxNodes).
  double nodePx = 2.0;
  int marginCells = 4;            // grid cells added around what the view sees
  std::optional<Box2> extentCrs;  // explicit crop in CRS metres; default: the view's need
  // Refuse views whose visible area is more void than this: a wrong nodata. A
  // region's outline counts too (lux_elev.tif's starter view is 51% void).
  double maxVoidFraction = 0.9;
  // grid.max_nodes: the node budget. A graded grid that needs more raises
  // nodePx, then the finest spacing; a uniform one is drawn at the smallest
  // power-of-two multiple of spacingM that fits. A coarser finest spacing is warned of.
  int maxNodes = 4'000'000;
  // Interior voids (nodata enclosed by data) up to the area of this many nodes
  // at spacingM are filled and drawn; larger ones, and every void touching the
  // DEM's edge, are not terrain.
  int maxFilledVoidNodes = 10'000;
};

// Which nodes of the global lattice (multiples of the spacing in CRS metres)
// the control grid spans.
struct GridSpan {
  glm::dvec2 origin{0.0};  // CRS position of the south-west node
  int nx = 0, ny = 0;
  double spacing = 0.0;     // GridParams::spacingM, or the multiple of it the node budget allows
  double nodesAsked = 0.0;  // nodes at GridParams::spacingM when that was over the budget, else 0
};

// The nodes covering `boxCrs` (grown outward to the lattice) inside the DEM's
// footprint box, at GridParams::spacingM or, when that needs more than
// GridParams::maxNodes, at the smallest power-of-two multiple of it within
// them. Fewer than 4 nodes per side is a usage Error that names grid.spacing_m.
GridSpan ChooseGridSpan(const Box2& boxCrs, const Box2& footprintBox, const GridParams& params);

struct TerrainModel {
  ControlGrid grid;                    // void-filled, true metres
  ReadReport read;                     // what the grid's finest level was read from
  std::vector<ReadReport> levelReads;  // each level read, finest first
  int levelsUsed = 1;                  // distinct spacings among the grid's columns and rows
  double nodePx = 0.0;                 // a graded grid's node size on screen, as used
  VoidFillReport voids;
  // Per node: 1 where the surface does not exist (a void touching the edge of
  // the data, or an interior void above GridParams::maxFilledVoidNodes). The
  // net is extended there from the data (FillVoids), but CutOutside drops those facets.
  std::vector<uint8_t> outside;
  size_t outsideNodes = 0;
  size_t interiorVoidNodes = 0;  // filled and drawn
  // Grid sides (west, east, south, north) that lie at the raster's edge, not
  // at a crop: the surface ends there because the data does.
  std::array<bool, 4> sideAtDataEdge{};
  double voidFractionInView = 0.0;        // of nodes inside the view region
  ViewRegion region;                      // world frame; empty when the view sees no terrain
  std::optional<BSplineSurface> surface;  // absent when the view sees no terrain
  double groundUnderEyeM = 0.0;           // exaggerated surface height below the viewpoint
  std::vector<std::string> warnings;
  double ingestSeconds = 0.0;
  double surfaceSeconds = 0.0;
};

// Builds the terrain model for a view: the grid covers what the view can see
// (or grid.extent), uniform or graded (GridParams::levels). Throws data Errors
// for a viewpoint outside the DEM or below the surface and for a mostly void view.
TerrainModel BuildTerrain(const Dem& dem, const Camera& camera, const GridParams& params);

// Surface parameters (u, v) of the point above a world (x, y), found by
// bisection on the monotone x(u) and y(v); nullopt outside the surface.
std::optional<glm::dvec2> ParamsAtXY(const BSplineSurface& surface, glm::dvec2 xy);

}  // namespace penrelief::terrain
