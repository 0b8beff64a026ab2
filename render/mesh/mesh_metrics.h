// Measurements of a tessellation against the exact surface, for stats,
// benchmarks and tests (not used to build anything).
#pragma once

#include <array>
#include <cstddef>

#include "render/mesh/raster.h"
#include "render/mesh/surface_mesh.h"
#include "render/terrain/bspline.h"
#include "render/terrain/camera.h"

namespace penrelief::mesh {

// Screen-space deviation between the TIN and the exact surface: at each facet
// centre and edge midpoint that projects inside the image, the distance in
// pixels between the projected TIN point and the projected surface point
// with its x and y (found from the interpolated (u, v); the same point where
// x and y are linear in u and v, and not on a graded net, where a facet on a
// plane lies on the surface but not at its interpolated parameters).
struct TessellationError {
  double maxPx = 0.0;
  double meanPx = 0.0;
  size_t samples = 0;
};
// With `seen` (a raster with facet ids), only facets seen in it count.
TessellationError MeasureTessellationError(const SurfaceMesh& mesh,
                                           const terrain::BSplineSurface& surface,
                                           const terrain::Camera& camera,
                                           const DepthRaster* seen = nullptr);

// A mesh as the view sees it, the one definition the far-field bench and
// `penrelief mesh --stats` share: facets, pixels covered in a depth raster at
// one sample per pixel, and the screen error over the facets that own a sample
// of it (hidden and back-facing patches are kept coarser than the bound on
// purpose; they draw nothing). `surface` may be null: no error is measured.
struct ViewMeasure {
  size_t facets = 0;
  size_t coveredPixels = 0;
  TessellationError seenError;
  double FacetsPerCoveredPixel() const {
    return coveredPixels ? static_cast<double>(facets) / static_cast<double>(coveredPixels) : 0.0;
  }
};
ViewMeasure MeasureMeshInView(const SurfaceMesh& mesh, const terrain::BSplineSurface* surface,
                              const terrain::Camera& camera);

// Edge directions on the ground plane, folded to [0, 180) degrees from east,
// in 12 bins of 15 degrees.
using DirectionHistogram = std::array<size_t, 12>;
DirectionHistogram EdgeDirectionHistogram(const SurfaceMesh& mesh);

// Diagonal balance: of the edges more than 5 degrees off both grid axes, the
// share that rises to the north-east (0.5 is unbiased; a co-circular
// Delaunay tie-break drives it towards 0 or 1).
double DiagonalBalance(const SurfaceMesh& mesh);

// How drainage edges follow the surface: for each vertex with a sink, the
// angle on the ground plane from the exact downhill direction (from the exact
// normal) to the edge, in degrees; and how edge directions cluster on the
// 45-degree directions of a regular grid.
struct DrainageDirectionError {
  size_t edges = 0;
  double meanSignedDeg = 0.0;  // bias: a skew to one side
  double rmsDeg = 0.0;
  double maxAbsDeg = 0.0;
  double snappedShare = 0.0;  // share within 2 degrees of a multiple of 45 (uniform: 4/45 = 0.089)
};
DrainageDirectionError MeasureDrainageDirections(const SurfaceMesh& mesh,
                                                 const BigVector<uint32_t>& sinks);

}  // namespace penrelief::mesh
