// The hachure drawing of a mesh job: the surface mask, silhouettes clipped to
// it, and evenly spaced fall lines on the exact surface (render/hachures.h,
// after Jobard and Lefer 1997 and Imhof 1965). Plain data in, plain data out.
#pragma once

#include "core/png_io.h"
#include "render/bspline.h"
#include "render/camera.h"
#include "render/contour_generator.h"
#include "render/hachures.h"
#include "render/strokes.h"
#include "render/surface_mesh.h"
#include "render/visibility.h"

namespace penrelief {

struct StrokeDrawing;
struct TerrainModel;

// Facets per pixel that give one facet per pen width squared on the paper:
// the model is only as fine as the pen can show.
double PenFacetsPerPixel(double mmPerPx, double penWidthMm);

// Silhouettes (the contour generator of the exact surface, or the mesh's
// facet edges with style.silhouettes = "facets") clipped to the mask, and
// hachures over the surface. `exists` says where the surface is drawn.
StrokeDrawing DrawHachureStrokes(const BSplineSurface& surface, const SurfaceMesh& mesh,
                                 const Camera& camera, const StyleParams& style,
                                 const HachureParams& params, const MaskParams& mask,
                                 const SurfaceExists& exists = {});

// Where a terrain model's surface is drawn (not at its outside nodes, as
// CutOutside); empty when it is drawn everywhere. Keeps a reference to model.
SurfaceExists ExistsIn(const TerrainModel& model, glm::dvec2 originXY);

// The target tone of the view (see ToneImage), from the mesh's own mask.
Image TargetTone(const BSplineSurface& surface, const SurfaceMesh& mesh, const Camera& camera,
                 const StyleParams& style, const HachureParams& params, const MaskParams& mask);

}  // namespace penrelief
