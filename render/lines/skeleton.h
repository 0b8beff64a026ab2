// Skeletal lines: valley lines (thalwegs) and ridge lines from flow
// accumulation on the exact surface, the "skeleton lines" Imhof draws under
// relief (Cartographic Relief Presentation, ch. 7) and the paper's future
// work (Mower 2010, "Future Work").
//
// The surface is sampled on a parameter grid; depressions are filled and
// every sample routed by the Priority-Flood (R. Barnes, C. Lehman and D.
// Mulla, "Priority-Flood: An optimal depression-filling and
// watershed-labeling algorithm for digital elevation models", Computers &
// Geosciences 2014) to its steepest lower neighbour of the eight (D8,
// O'Callaghan and Mark 1984), or across a filled flat to the sample it was
// flooded from. A valley line runs where the upstream area exceeds a
// threshold; ridge lines are the valley lines of the negated surface.
#pragma once

#include <cstdint>
#include <vector>

#include "render/lines/contour_generator.h"
#include "render/lines/strokes.h"
#include "render/terrain/bspline.h"

namespace penrelief::lines {

struct SkeletonParams {
  bool enabled = false;      // style.skeleton
  bool valleys = true;       // valley lines (false where the rivers draw them)
  bool ridges = true;        // style.skeleton_ridges: ridge lines as well as valley lines
  double minAreaM2 = 2.5e5;  // style.skeleton_min_area_m2: upstream ground area that starts a line
  int samplesPerSpan = 2;    // style.skeleton_samples_per_cell: grid samples per knot span
  // Width graded by accumulation: minWidthPt at the threshold, maxWidthPt
  // at 100 times it (logarithmically between), set by the drawing method.
  double minWidthPt = 0.85;
  double maxWidthPt = 2.0;
};

// Rivers: the valley lines drawn as water (StrokeClass::Water) for a blue
// pen, as on Imhof's and the Swiss relief maps. Width grows with the drained
// area as channels do, w = w0 (A / A0)^exponent (Leopold and Maddock 1953,
// "The hydraulic geometry of stream channels": width ~ discharge^0.5, and
// discharge ~ drained area), from the pen's width at the source threshold
// A0 up to maxWidthPt, and tapers at the source.
struct RiverParams {
  bool enabled = false;      // style.rivers
  double minAreaM2 = 5e5;    // style.river_min_area_m2: the drained area where a river starts
  double maxWidthPt = 3.0;   // style.river_max_width_pt: the widest river
  double exponent = 0.5;     // style.river_width_exponent
  double minWidthPt = 0.85;  // w0: the water pen's width, set by the drawing method
  // The source tapers from a quarter of w0 over this many flow-grid samples.
  int taperSamples = 4;
};

// A river's width at drained area `areaM2`, `fromSource` flow-grid samples
// below its source: non-decreasing downstream.
double RiverWidthPt(const RiverParams& params, double areaM2, int fromSource);

// Flow routing of the samples: receiver index (or kNoReceiver at an outlet:
// the grid's edge and samples beside the outside, where water leaves, and
// outside the surface) and upstream ground area including the sample (each
// sample's cell reaches half way to its neighbours, so the outlets' areas
// sum to the surface's).
struct FlowGrid {
  static constexpr uint32_t kNoReceiver = UINT32_MAX;
  int nx = 0, ny = 0;
  std::vector<double> us, vs;     // sample parameters, sample (i, j) is j * nx + i
  std::vector<glm::dvec3> world;  // surface points
  std::vector<uint8_t> inside;    // 1 where the surface is drawn
  std::vector<uint32_t> receiver;
  std::vector<double> areaM2;
};

// Routes flow down the surface (sign 1) or down the negated surface (-1, for ridges).
FlowGrid RouteFlow(const terrain::BSplineSurface& s, int samplesPerSpan, int sign,
                   const SurfaceExists& exists);

struct SkeletonStats {
  size_t samples = 0;
  size_t valleyLines = 0;
  size_t ridgeLines = 0;
  size_t riverLines = 0;
  double seconds = 0.0;
};

// Valley (and ridge) lines where the upstream area is at least
// params.minAreaM2, each from its head down to an outlet or to the larger
// stream it joins, smoothed along the line in parameter space and lifted
// onto the exact surface; appended to `out` as StrokeClass::Skeleton in
// world coordinates (clip them with ClipToVisible).
void ExtractSkeleton(const terrain::BSplineSurface& s, const SkeletonParams& params,
                     const SurfaceExists& exists, StrokeSet& out, SkeletonStats* stats = nullptr);

// The rivers: valley lines where the drained area is at least
// rivers.minAreaM2, on the flow grid of `grid` (its samples per span), traced
// as ExtractSkeleton traces them, less the tributaries shorter than their
// taper; appended as StrokeClass::Water in world coordinates, each with
// widths that grow downstream.
void ExtractRivers(const terrain::BSplineSurface& s, const SkeletonParams& grid,
                   const RiverParams& rivers, const SurfaceExists& exists, StrokeSet& out,
                   SkeletonStats* stats = nullptr);

}  // namespace penrelief::lines
