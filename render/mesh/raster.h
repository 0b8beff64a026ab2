// The CPU reference rasterizer: the surface mask of the paper (its depth, as
// the z-buffer an emissive background-coloured surface leaves) plus the facet
// seen at each sample. Later GPU back ends must reproduce it.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/png_io.h"
#include "render/mesh/surface_mesh.h"
#include "render/terrain/camera.h"

namespace penrelief::mesh {

// Samples sit at ((x + 0.5) / supersample, (y + 0.5) / supersample) in pixels.
struct DepthRaster {
  int width = 0;  // samples
  int height = 0;
  int supersample = 1;        // samples per pixel side
  BigVector<float> invDepth;  // 1 / depth along the view axis; 0 where no surface (sky)
  BigVector<uint32_t> facet;  // nearest facet per sample, kNoFacet for sky

  size_t Index(int x, int y) const { return static_cast<size_t>(y) * width + x; }
};

// Rasterizes every facet of the mesh (both facings, clipped at the near
// plane) with a watertight top-left fill rule on 1/256-sample fixed point.
// Facet ids are kept only when asked for (previews need them; masks do not).
DepthRaster RasterizeDepth(const SurfaceMesh& mesh, const terrain::Camera& camera, int supersample,
                           bool withFacetIds = false);

// The same into an existing raster (sized for `camera` at its supersample):
// each sample keeps the nearer of what it holds and the mesh, so a large mesh
// can be drawn in parts. Facet ids are written when the raster has them.
void RasterizeDepthInto(DepthRaster& raster, const SurfaceMesh& mesh,
                        const terrain::Camera& camera);
// The same in bands of rows on `threads` threads; the raster is the same on any number.
void RasterizeDepthInto(DepthRaster& raster, const SurfaceMesh& mesh, const terrain::Camera& camera,
                        int threads);

// Pixels (not samples) the surface covers at least partly.
size_t CoveredPixels(const DepthRaster& raster);

// A grey shaded view of the mesh for previews: Lambertian shading of each
// visible facet under a light (azimuth clockwise from north, altitude in
// degrees), averaged over the samples of each pixel; sky is white.
// Precondition: the raster has facet ids.
Image ShadeMesh(const SurfaceMesh& mesh, const DepthRaster& raster, double lightAzimuthDeg,
                double lightAltitudeDeg);

// The unit vector towards a light at an azimuth (clockwise from north) and altitude, degrees.
glm::dvec3 LightVector(double azimuthDeg, double altitudeDeg);

}  // namespace penrelief::mesh
