// The multi-resolution control net (issue 23): a rectilinear grid whose
// columns and rows are closest together near the eye and further apart with
// distance, so a control cell spans about the same few pixels wherever it is
// seen. Spacings are the finest one times powers of two (levels), each column
// and row on the lattice of its own spacing, each step at most twice the one
// before it; the heights of a node are read at the level of its coarser
// step, blended where the steps double so they change smoothly. The surface
// over it is still one uniform cubic B-spline in (u, v) (bspline.h), with
// x(u) and y(v) cubic B-splines of increasing abscissae: C2 in (u, v), and,
// as x'(u) and y'(v) are positive, C2 as a height field.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "render/terrain/camera.h"
#include "render/terrain/control_grid.h"
#include "render/terrain/dem.h"
#include "render/terrain/geometry.h"

namespace penrelief::terrain {

// How a view grades the net: a node spacing spans about `nodePx` pixels (the
// power-of-two spacing nearest on a log scale, so within a factor of sqrt 2)
// where the view is nearest it, and is never finer than `finestM` (nor
// coarser than the top level, nor more than twice the step before it).
struct GradingRule {
  double finestM = 50.0;  // level 0
  int levels = 1;         // spacings finestM * 2^k, k < levels
  double nodePx = 2.0;
  glm::dvec3 eyeCrs{0.0};    // CRS metres; z in the exaggerated frame
  double focalPx = 0.0;      // perspective views
  double orthoPxPerM = 0.0;  // orthographic views: pixels per metre everywhere
  double groundTopM = 0.0;   // the highest ground, exaggerated: the eye is no nearer in z

  // The spacing a point at these horizontal and vertical distances from the eye asks for,
  // before levels: nodePx over the pixels per metre there, at least finestM.
  double WantedAt(double distanceM) const;
  // The same at a CRS point (its nearest ground is at groundTopM).
  double Wanted(glm::dvec2 crs) const;
  // The level whose spacing, a power-of-two multiple of finestM, is nearest
  // `wanted` on a log scale (NearestPowerOfTwoExponent; rounding down put a
  // 30 m DEM seen at 30 m a pixel on 1 px nodes, 2.8 facets per covered pixel).
  int LevelOf(double wanted) const;
  double SpacingOf(int level) const;
};

// The grading for a camera (the eye placed in CRS by the camera's origin).
GradingRule GradingFor(const Camera& camera, double finestM, int levels, double nodePx,
                       double groundTopM);

// Node positions along one axis: from the eye's position (clamped to the
// range) outward, each node on the lattice of its spacing (a multiple of it in
// CRS metres), the spacing the one `rule` asks for at the step's near end,
// where `acrossM` is the least distance to the eye across the axis; at most
// twice the previous step; nodes cover [boxLo, boxHi] outward to the lattice
// and stay within [insideLo, insideHi] (the last step there as coarse as it is:
// the data's edge may be up to one step beyond the last node).
std::vector<double> GradeAxis(double boxLo, double boxHi, double insideLo, double insideHi,
                              double eye, double acrossM, const GradingRule& rule);

struct GradedSpan {
  std::vector<double> xs, ys;
  GradingRule rule;         // as used: nodePx raised, or finestM doubled, to fit the budget
  double nodesAsked = 0.0;  // nodes at the asked finestM and nodePx, when that was over the budget
};

// The graded nodes covering `boxCrs` inside `footprintBox` for `rule`, within
// `maxNodes`: when more are needed, nodePx rises (the near field keeps the
// finest spacing), and past kMaxNodePx the finest spacing doubles. Fewer than
// 4 nodes per side is a usage Error naming grid.spacing_m.
GradedSpan ChooseGradedSpan(const Box2& boxCrs, const Box2& footprintBox, GradingRule rule,
                            int maxNodes);
inline constexpr double kMaxNodePx = 64.0;

// The heights at the span's nodes: each level read from the DEM at its
// spacing (Dem::Resample over the nodes that use it; when both axes are at
// the finest spacing, the uniform grid itself, xs and ys empty), and each node taking the level of
// the coarser of its column's and row's steps, blended over the three nodes
// where a step doubles (bilinear within each level's grid). Where one of a
// node's two levels has no data the other alone; NaN where neither has. One
// ReadReport per level read, finest first.
ControlGrid ResampleGraded(const Dem& dem, const GradedSpan& span, const Box2& footprintBox,
                           std::vector<ReadReport>& reads);

}  // namespace penrelief::terrain
