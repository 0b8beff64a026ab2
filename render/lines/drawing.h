// The strokes drawn on one mesh for one camera, with their timings: the
// paper's method (the mask, drainage form lines, facet-edge silhouettes, the
// clip). Each stage is a pure function elsewhere; this only sequences them.
#pragma once

#include "render/lines/contour_generator.h"
#include "render/lines/hachures.h"
#include "render/lines/strokes.h"
#include "render/lines/visibility.h"
#include "render/mesh/surface_mesh.h"
#include "render/terrain/camera.h"

namespace penrelief::lines {

struct DrawingTimes {
  double mask = 0.0;  // depth raster (DrawStrokes: what it adds beside the strokes it runs with)
  double silhouettes = 0.0;  // facing, silhouette edges, chaining
  double formLines = 0.0;    // drainage, widths, chaining
  double visibility = 0.0;   // clipping against the mask
  double skeleton = 0.0;     // valley and ridge lines (style.skeleton)
  double Total() const { return mask + silhouettes + formLines + visibility + skeleton; }
};

// The strokes drawn on one mesh for one camera.
struct StrokeDrawing {
  StrokeSet candidates;  // every stroke on the surface, world space
  StrokeSet visible;     // visible pieces with page coordinates
  FormLineStats formLines;
  HachureStats hachures;   // style.method = "hachures" only
  SkeletonStats skeleton;  // style.skeleton = true
  ContourStats contour;    // the smooth silhouettes (hachures with style.silhouettes = "contour")
  ClipStats clip;
  DrawingTimes times;
};

// Silhouettes and form lines of a mesh, clipped to what the camera sees.
StrokeDrawing DrawStrokes(const mesh::SurfaceMesh& mesh, const terrain::Camera& camera,
                          const StyleParams& style, const MaskParams& mask);

// The same against a mask made elsewhere (say on the GPU); times.mask is left 0.
StrokeDrawing DrawStrokes(const mesh::SurfaceMesh& mesh, const terrain::Camera& camera,
                          const StyleParams& style, const VisibilityMask& mask);

}  // namespace penrelief::lines
