// Hachures for the pen: fall lines on the exact surface (render/lines/fall_lines.h),
// seeded and separated on the page by Jobard and Lefer's evenly-spaced
// streamlines (B. Jobard and W. Lefer, "Creating evenly-spaced streamlines of
// arbitrary density", Visualization in Scientific Computing 1997), with a
// separation that varies with the tone, as Imhof (Cartographic Relief
// Presentation, ch. 9) and Davis grade slope hachures by their spacing.
//
// Tone is the paper's W / MW (Mower 2010, equations 2-4), so light, MW and SW
// keep their meaning. With a pen of width p a line every d_sep = p / tone
// covers the fraction `tone` of the paper. New lines end where they come
// within d_test of another line (never nearer than 0.8 of their width:
// nearer, ink only overlaps), at flats, where the surface turns away from
// the eye or is hidden (the mask), below the minimum tone, and at the page
// edge. Jobard and Lefer's d_test = d_sep / 2 lets converging lines crowd
// and leaves gaps up to 2 d_sep; d_test = 0.8 d_sep with d_sep shortened by
// `density` makes up most of the tone (bench/bench_hachures.cc). The lines
// are then fitted to the tone as Turk and Banks fit streamlines to an image
// (G. Turk and D. Banks, "Image-guided streamline placement", SIGGRAPH
// 1996): whole lines dropped and lines added wherever that lowers the squared
// difference of the page's ink and the target tone, both blurred at 1 mm,
// the scale the pen bench compares them at (docs/bench/pen.md).
#pragma once

#include <cstdint>
#include <vector>

#include "core/png_io.h"
#include "render/lines/skeleton.h"
#include "render/lines/strokes.h"
#include "render/lines/visibility.h"
#include "render/mesh/raster.h"
#include "render/terrain/bspline.h"
#include "render/terrain/camera.h"

namespace penrelief::lines {

enum class DrawMethod : uint8_t { Drainage, Hachures };
// How tone is made: by spacing one pen width, by width at a fixed spacing
// (MW apart), or both (width from the pen to MW, spacing to match).
enum class ToneMode : uint8_t { Spacing, Width, Both };
// Silhouettes of the hachure drawing: the exact surface's contour generator
// (render/lines/contour_generator.h) or the mesh's facet edges (strokes.h).
enum class SilhouetteMode : uint8_t { Contour, Facets };

struct HachureParams {
  DrawMethod method = DrawMethod::Drainage;  // style.method
  ToneMode tone = ToneMode::Spacing;         // style.tone
  double penWidthMm = 0.3;                   // style.pen_width_mm (render --machine: the pen's)
  double minTone = 0.05;                     // style.min_tone: whiter than this stays paper
  // style.max_tone: the darkest tone drawn. W / MW from min_tone up is mapped
  // linearly onto [min_tone, max_tone] (CeiledTone), and evenly spaced lines
  // never cover more of the paper than that: at 0.5 the darkest slope is
  // lines one pen wide with a pen width of paper between them, as engravers
  // keep even the steepest shadow distinct lines (Imhof, ch. 9); Jobard and
  // Lefer's d_sep is then 2 pen widths. Measured on the demo (issue 22,
  // penrelief_bench --only pen): no terrain above 70% ink at 0.5, against
  // 8% at 1.
  double maxTone = 0.5;
  double minLengthMm = 1.0;  // style.hachure_min_length_mm: shorter lines dropped
  // style.hachure_density: Jobard and Lefer's lines stand between d_sep and
  // 2 d_sep apart (a seed needs d_sep from every line), so the ink falls
  // short of the tone; d_sep = pen / (density tone) makes up most of it and
  // the fit to the tone the rest. With the fit, 1.2: the demo's tone corr
  // is 0.908, 0.921, 0.919, 0.916, 0.912 at 1 to 1.4, and from 1.3 the ink
  // on a converging slope is less even, at 1.4 its line ends in rows
  // (tests/hachures_test.cc).
  double density = 1.2;
  double testRatio = 0.8;       // style.hachure_test_ratio: d_test / d_sep (Jobard and Lefer: 0.5)
  double strokeLengthMm = 0.0;  // style.hachure_length_mm: 0 whole lines, else staggered dashes
  // Local error of one integration step and the longest step, in pen widths
  // on the page (converted to ground metres at each step's depth).
  double tolerancePen = 0.02;
  double maxStepPen = 1.5;
  double seedScanPen = 4.0;  // the page is scanned for empty places at this pitch
  SilhouetteMode silhouettes = SilhouetteMode::Contour;  // style.silhouettes
  double contourCellPen = 8.0;  // contour generator grid cells, in pen widths on the page
  SkeletonParams skeleton;      // style.skeleton*: valley and ridge lines
  RiverParams rivers;           // style.rivers*: valley lines as rivers, for a blue pen
  // The pens of the skeleton and the rivers (0: the hachures' pen): their
  // narrowest lines (render --machine: the pens [pens] maps them to).
  double skeletonPenMm = 0.0, riverPenMm = 0.0;
  // The fit to the tone (Turk and Banks) after the placement; the preview
  // leaves it out of its slider frames and fits once the sliders rest.
  bool fitTone = true;
};

// About the size the eye merges hachures over into a tone, in page mm: the
// Gaussian sigma of the tone fit and of the bench's comparison with the
// paper, and the side of the page coverage's box (run twice).
inline constexpr double kToneBlurMm = 1.0;

// The share of the page another pen's ink covers, averaged over a disc
// about kToneBlurMm across.
struct PageCoverage {
  int width = 0, height = 0;
  double pxPerMm = 4.0;
  std::vector<float> cover;  // 0 paper .. 1 ink, row 0 at the page's top
  // The share at a page point (0 off the page).
  double At(glm::dvec2 pageMm) const;
};

// The ink of `strokes` (visible, page mm) of the classes in `classes` (bit
// c for class c), blurred by a box of kToneBlurMm on a side, run twice.
PageCoverage CoverageOf(const StrokeSet& strokes, unsigned classes, double pxPerMm = 4.0);

// The tone the hachures must lay so that, with `cover` of the paper already
// inked underneath or on top, the page shows `target`: 1 - (1 - t)(1 - c) = target.
double ToneLeft(double target, double cover);

// Tone of a surface point with unit normal n: W / MW, clamped to [0, 1].
double HachureTone(const glm::dvec3& unitNormal, const glm::dvec3& light, const StyleParams& style);

// The tone drawn for a target tone W / MW: below min_tone unchanged (paper),
// [min_tone, 1] mapped linearly onto [min_tone, max_tone].
double CeiledTone(double tone, const HachureParams& params);

// Line width (mm) and separation (mm) that give `tone` in the chosen mode.
struct ToneLayout {
  double widthMm = 0.0;
  double sepMm = 0.0;
  double testMm = 0.0;  // d_test
};
ToneLayout LayoutForTone(double tone, const StyleParams& style, const HachureParams& params);

struct HachureStats {
  size_t seedsTried = 0;  // candidate seeds lifted onto the surface
  size_t lines = 0;       // fall lines kept (before cutting into dashes)
  size_t dropped = 0;     // lines shorter than the minimum length
  size_t steps = 0;       // accepted integration steps
  double lengthMm = 0.0;  // page length of the kept lines
  double seconds = 0.0;
};

// Evenly spaced fall lines over what the camera sees, fitted to the tone, appended to `out` as
// form lines with world and page coordinates (out must have page
// coordinates for all its points). `depth` is the surface's depth raster
// (where page points are lifted onto the surface from); `mask` the
// visibility test.
// With `others`, the tone at a point is what their ink leaves (ToneLeft), and the fit counts their
// ink.
void TraceHachures(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                   const mesh::DepthRaster& depth, const VisibilityMask& mask,
                   const StyleParams& style, const HachureParams& params, StrokeSet& out,
                   HachureStats* stats = nullptr, const PageCoverage* others = nullptr);

// The target tone per pixel of the view (W / MW on the exact surface at the visible point, for
// hachures through CeiledTone; 0 below the minimum tone), as gray ink with alpha: gray 255 is
// paper, 0 solid ink; alpha 0 where the view sees no terrain, only the surface's very edge (where
// no ray hit converges), or its underside past the model's edge (no slope faces the eye there).
Image ToneImage(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                const mesh::DepthRaster& depth, const StyleParams& style,
                const HachureParams& params);

}  // namespace penrelief::lines
