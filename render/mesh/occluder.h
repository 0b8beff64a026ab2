// The conservative occluder of tessellation planning: each measured patch's
// (or far block's) 3 x 3 sample facets, lowered so the true surface lies above
// them, rasterized at half the image resolution and reduced to blocks of
// samples that hold their farthest depth. What it hides, the surface hides (a
// ray from above that passes under it passes under the surface).
#pragma once

#include <array>
#include <vector>

#include <glm/glm.hpp>

#include "render/mesh/raster.h"
#include "render/mesh/surface_mesh.h"
#include "render/terrain/bspline.h"
#include "render/terrain/camera.h"
#include "render/terrain/geometry.h"

namespace penrelief::mesh {

// Occlusion: blocks of this many pixels per side (even), and the factor on the
// control-net bound of how far the surface dips below its sample facets.
constexpr int kOccluderBlock = 4;
constexpr double kOccluderSafety = 2.0;
// The occluder is rasterized in parts of this many facets, so it never holds more.
constexpr size_t kOccluderPart = 1 << 18;
// Patches of at least this screen area (px^2) that nearer terrain hides in
// part get facets for their seen share only, measured over kPartialSide^2 pieces.
constexpr double kPartialMinAreaPx = 32.0;
constexpr int kPartialSide = 4;

// The occluder's camera: the same frustum at half the image resolution.
terrain::Camera HalfCamera(const terrain::Camera& camera);

// How far the surface over a block of s x s patches (1 x 1: a patch) can dip
// below facets through its 3 x 3 samples, from the second differences of its
// control heights: they bound z's second derivatives (for uniform knots
// exactly; kOccluderSafety covers the clamped ends).
inline double OccluderDrop(int s, double duu, double duv, double dvv) {
  return kOccluderSafety * s * s * 0.25 * 0.25 / 2.0 * (duu + 2 * duv + dvv);
}

// On a graded net (x, y not linear in u, v) a facet through surface samples
// also leaves the surface sideways, by up to the second differences of the
// control abscissae; seen in z, by at most the steepest control slope times
// them. Added to duu and dvv (0 on a uniform net).
struct SidewaysBend {
  double uu = 0.0, vv = 0.0;
};
SidewaysBend SidewaysBendOf(const terrain::ControlNet& net, int i0, int i1, int j0, int j1);

// The occluder's share of one patch: its 3 x 3 sample facets, lowered by
// `zBelow` so the surface lies above them.
void AddOccluderFacets(const std::array<glm::dvec3, 9>& samples, double zBelow,
                       SurfaceMesh& occluder);

// The occluder reduced to blocks of `side` x `side` samples, each holding the
// farthest occluder sample in it (as inverse depth; 0 where any sample
// misses). Hides(box, nearest) holds when every block under a screen box
// (half-resolution samples), and one more all round for safety, holds an
// occluder nearer than `nearest`: then the surface hides all of it.
struct OccluderBlocks {
  int side = kOccluderBlock / 2;  // half-resolution samples per block side
  int bw = 0, bh = 0;
  BigVector<float> farthest;

  int BlockOf(double sample) const;
  // With `wholly`, a box that reaches off the image is never hidden (the
  // occluder says nothing there); without, only its part on the image counts.
  bool Hides(const terrain::Box2& box, double nearest, bool wholly) const;
};

OccluderBlocks BlocksOf(const DepthRaster& r, int samplesPerBlock);

// The share of patch (pu, pv)'s screen area that nearer terrain does not
// hide, over kPartialSide x kPartialSide pieces between surface samples (see
// occluder.cc).
double VisibleShare(const OccluderBlocks& ob, const terrain::BSplineSurface& surface, int pu,
                    int pv, double nearM, const terrain::Camera& halfCam);

}  // namespace penrelief::mesh
