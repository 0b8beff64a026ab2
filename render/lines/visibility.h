// Clipping strokes to what the viewer sees, against the surface mask (the
// paper's z-buffer of the emissive surface, Figure 6). The result stays
// vector: pieces of polylines, cut where visibility changes.
#pragma once

#include "render/lines/strokes.h"
#include "render/mesh/raster.h"
#include "render/terrain/camera.h"

namespace penrelief::lines {

struct MaskParams {
  int supersample = 2;  // mask samples per pixel side
  // Relative depth slack, see VisibilityMask. On Figure 13, tolerances from 0
  // to 1e-3 change the visible length by 5 mm in 351,519 mm (the 3 x 3
  // neighbourhood does the work); 5e-3 lets 370 mm of hidden line through.
  double depthTolerance = 3e-4;
};

// The depth test strokes are clipped against. A stroke point at depth d is
// visible when some mask sample within one sample spacing of it (its 3 x 3
// neighbourhood) holds a surface no nearer than d (1 - depthTolerance), or
// sky. Points on the visible surface thus pass even though the nearest
// samples sit up to half a sample away on a sloping surface, and points
// behind nearer terrain fail except within one sample of its outline.
class VisibilityMask {
 public:
  // Takes the raster's depth buffer over (pass a copy to keep it).
  VisibilityMask(mesh::DepthRaster raster, const terrain::Camera& camera, double depthTolerance);
  // Visible, and inside the image and in front of the near plane.
  bool Visible(const glm::dvec3& world) const;
  // The same test for a point already projected: pixel position and 1/depth.
  bool VisibleAt(glm::dvec2 px, double invDepth) const {
    double sx = px.x * ss_, sy = px.y * ss_;
    if (!(sx >= 0 && sy >= 0 && sx < width_ && sy < height_)) return false;
    float far = farthestInvDepth[static_cast<size_t>(sy) * width_ + static_cast<size_t>(sx)];
    return invDepth >= far * keep_;
  }
  int supersample() const { return ss_; }

 private:
  terrain::Camera camera_;
  int width_, height_, ss_;
  double keep_;                       // 1 - depthTolerance
  BigVector<float> farthestInvDepth;  // min of 1/depth over each sample's 3 x 3 neighbourhood
};

struct ClipStats {
  size_t samples = 0;  // visibility tests made
};

// Cuts every stroke into its visible pieces (bisecting each change of
// visibility to 1/32 of a sample step) and fills page coordinates.
StrokeSet ClipToVisible(const StrokeSet& strokes, const VisibilityMask& mask,
                        const terrain::Camera& camera, ClipStats* stats = nullptr);

// Length of each class's strokes in page millimetres (needs page coordinates).
std::array<double, kStrokeClassCount> PageLengthMm(const StrokeSet& strokes);

}  // namespace penrelief::lines
