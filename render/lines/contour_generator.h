// Smooth silhouettes: the contour generator of the exact B-spline surface,
// the curve where the normal is perpendicular to the eye ray, n . (eye - p) = 0
// (Koenderink, "What does the occluding contour tell us about solid shape?",
// Perception 1984; located on a parametric surface as in Hertzmann and Zorin,
// "Illustrating smooth surfaces", SIGGRAPH 2000, section 3: sign changes of
// g = n . (eye - p) on a parameter grid, refined on the surface itself, and
// chained cell to cell by marching squares). Unlike the facet-edge
// silhouettes of strokes.h it does not follow the mesh's staircase.
#pragma once

#include <functional>

#include "render/lines/strokes.h"
#include "render/terrain/bspline.h"
#include "render/terrain/camera.h"

namespace penrelief::lines {

struct ContourParams {
  double cellPx = 4.0;        // the parameter grid's cells span about this many pixels on screen
  int maxCellsPerPatch = 64;  // per patch side
  size_t maxGridPoints = 6'000'000;  // past it the cells grow alike
};

struct ContourStats {
  size_t gridPoints = 0;  // g evaluated on the parameter grid
  size_t crossings = 0;   // zero crossings refined on the surface
  size_t chains = 0;      // polylines before clipping
  double seconds = 0.0;
};

// Where the surface is drawn (the mesh is cut where the data ends); an empty
// function means everywhere.
using SurfaceExists = std::function<bool(const glm::dvec3& world)>;

// g(u, v) = N . ToEye(p) / (|N| |ToEye(p)|), N = p_u x p_v: the cosine
// between the surface normal and the ray to the eye (parallel rays in an
// orthographic view). Zero on the contour generator.
double ContourCosine(const terrain::BSplineSurface& s, const terrain::Camera& camera,
                     glm::dvec2 uv);

// The contour generator of the patches the camera may see, refined on the
// exact surface to |g| < 1e-9 (or a parameter interval of 1e-12) and chained
// into polylines (closed loops repeat their first point), appended to `out`
// as silhouettes with style.silhouetteWidthPt. World coordinates only:
// clip them with ClipToVisible.
void ExtractContourGenerator(const terrain::BSplineSurface& s, const terrain::Camera& camera,
                             const StyleParams& style, const ContourParams& params,
                             const SurfaceExists& exists, StrokeSet& out,
                             ContourStats* stats = nullptr);

// Drops the visible pieces of class `cls` shorter than minMm on the page (a
// pen draws them as dots): where the contour generator grazes the surface
// the mask cuts it into specks. Needs page coordinates.
StrokeSet DropShortPieces(const StrokeSet& set, StrokeClass cls, double minMm);

}  // namespace penrelief::lines
