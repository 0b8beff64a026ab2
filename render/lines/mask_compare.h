// Agreement of two surface masks (say the GPU's and RasterizeDepth's), in the
// terms the visibility test uses: a sample agrees when both are sky, or both
// hold surface and each one's depth passes the other's VisibilityMask test
// (no nearer than the farthest of the other's 3 x 3 neighbourhood, within
// the relative depth tolerance).
#pragma once

#include <cstddef>

#include "core/png_io.h"
#include "render/mesh/raster.h"

namespace penrelief::lines {

struct MaskAgreement {
  size_t covered = 0;   // samples either mask covers
  size_t agreeing = 0;  // of those, samples that agree
  size_t onlyA = 0;     // surface in a, sky in b
  size_t onlyB = 0;     // sky in a, surface in b
  double Share() const { return covered ? static_cast<double>(agreeing) / covered : 1.0; }
};

// Precondition: a and b have the same size.
MaskAgreement CompareMasks(const mesh::DepthRaster& a, const mesh::DepthRaster& b,
                           double depthTolerance);

// Intersection over union of the inked pixels (darker than `threshold`) of
// two grey images of one size; 1 when neither has ink.
double InkIoU(const Image& a, const Image& b, uint8_t threshold = 128);

// Pixels darker than `threshold`: a drawing's ink, to tell a page from a blank one.
size_t InkedPixels(const Image& image, uint8_t threshold = 128);

}  // namespace penrelief::lines
