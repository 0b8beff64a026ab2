// The hachure drawing of a mesh job: the surface mask, silhouettes clipped to
// it, and evenly spaced fall lines on the exact surface (render/lines/hachures.h,
// after Jobard and Lefer 1997 and Imhof 1965). Plain data in, plain data out.
#pragma once

#include "core/png_io.h"
#include "render/lines/contour_generator.h"
#include "render/lines/hachures.h"
#include "render/lines/strokes.h"
#include "render/lines/visibility.h"
#include "render/mesh/surface_mesh.h"
#include "render/terrain/bspline.h"
#include "render/terrain/camera.h"

namespace penrelief::terrain {
struct TerrainModel;
}

namespace penrelief::lines {

struct StrokeDrawing;

// Facets per pixel that give one facet per pen width squared on the paper:
// the model is only as fine as the pen can show.
double PenFacetsPerPixel(double mmPerPx, double penWidthMm);

// Silhouettes (the contour generator of the exact surface, or the mesh's
// facet edges with style.silhouettes = "facets") clipped to the mask, and
// hachures over the surface. `exists` says where the surface is drawn.
StrokeDrawing DrawHachureStrokes(const terrain::BSplineSurface& surface,
                                 const mesh::SurfaceMesh& mesh, const terrain::Camera& camera,
                                 const StyleParams& style, const HachureParams& params,
                                 const MaskParams& mask, const SurfaceExists& exists = {});

// Where a terrain model's surface is drawn (not at its outside nodes, as
// CutOutside); empty when it is drawn everywhere. Keeps a reference to model.
SurfaceExists ExistsIn(const terrain::TerrainModel& model, glm::dvec2 originXY);

// The target tone of the view (see ToneImage), from the mesh's own mask.
Image TargetTone(const terrain::BSplineSurface& surface, const mesh::SurfaceMesh& mesh,
                 const terrain::Camera& camera, const StyleParams& style,
                 const HachureParams& params, const MaskParams& mask);

}  // namespace penrelief::lines
