#include "render/mesh/facet_cull.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.h"

namespace penrelief::mesh {
namespace {

// The 3 x 3 minimum of a raster (clamped at its sides).
BigVector<float> Eroded(const BigVector<float>& f, int w, int h) {
  BigVector<float> rows(f.size()), out(f.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      float m = f[i];
      if (x > 0) m = std::min(m, f[i - 1]);
      if (x + 1 < w) m = std::min(m, f[i + 1]);
      rows[i] = m;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      float m = rows[i];
      if (y > 0) m = std::min(m, rows[i - w]);
      if (y + 1 < h) m = std::min(m, rows[i + w]);
      out[i] = m;
    }
  return out;
}

}  // namespace

FacetCull::FacetCull(const terrain::Camera& camera, const OccluderBlocks* occluder, int threads)
    : camera_(camera),
      planes_(camera.FrustumPlanes()),
      halfCam_(HalfCamera(camera)),
      threads_(threads) {
  if (!occluder || occluder->farthest.empty()) return;
  width_ = occluder->bw;
  height_ = occluder->bh;
  eroded_ = Eroded(occluder->farthest, width_, height_);
}

void FacetCull::CodeVertices(const SurfaceMesh& mesh, size_t first, size_t end) {
  if (outcode_.size() < end) {
    outcode_.resize(end);
    code_.resize(end);
  }
  const bool occ = !eroded_.empty();
  // A few vertices (a block's interior redone) are coded on the caller's thread.
  ForEachChunk(end - first, end - first < (size_t{1} << 14) ? 1 : threads_,
               [&](size_t, size_t b, size_t e) {
                 for (size_t v = first + b; v < first + e; ++v) {
                   const glm::dvec3& p = mesh.positions[v];
                   uint8_t code = 0;
                   for (int k = 0; k < 5; ++k)
                     if (planes_[k].Distance(p) < 0.0) code |= static_cast<uint8_t>(1u << k);
                   outcode_[v] = code;
                   if (!occ) continue;
                   const terrain::ScreenPoint sp = halfCam_.Project(p);
                   Code& c = code_[v];
                   c.depth = sp.depth;
                   if (!(sp.depth > camera_.nearM())) continue;
                   // The sample under the point, as OccluderBlocks::BlockOf finds it at one sample
                   // a block.
                   c.x = static_cast<int>(std::floor(std::clamp(sp.px.x, -8.0, 1e8)));
                   c.y = static_cast<int>(std::floor(std::clamp(sp.px.y, -8.0, 1e8)));
                 }
               });
}

// OccluderBlocks::Hides(box, nearest, wholly) of the facet's screen box at
// one sample a block: the box and one sample all round must lie on the
// image, and every occluder sample there be nearer than the facet's nearest
// vertex; the eroded raster holds the all-round part.
bool FacetCull::Hidden(const std::array<uint32_t, 3>& t) const {
  if (eroded_.empty()) return false;
  double nearest = std::numeric_limits<double>::infinity();
  int x0 = std::numeric_limits<int>::max(), y0 = x0, x1 = std::numeric_limits<int>::min(), y1 = x1;
  for (uint32_t v : t) {
    const Code& c = code_[v];
    if (!(c.depth > camera_.nearM())) return false;
    nearest = std::min(nearest, c.depth);
    x0 = std::min(x0, c.x), x1 = std::max(x1, c.x);
    y0 = std::min(y0, c.y), y1 = std::max(y1, c.y);
  }
  if (x0 - 1 < 0 || y0 - 1 < 0 || x1 + 1 >= width_ || y1 + 1 >= height_) return false;
  const double need = (1.0 + 1e-6) / nearest;  // occluder inverse depth must exceed this
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      if (!(eroded_[static_cast<size_t>(y) * width_ + x] > need)) return false;
  return true;
}

void FacetCull::From(Facets& facets, size_t first, TessellationStats& stats) const {
  size_t kept = first;
  for (size_t f = first; f < facets.size(); ++f) {
    const std::array<uint32_t, 3> t = facets[f];
    if (outcode_[t[0]] & outcode_[t[1]] & outcode_[t[2]]) {
      ++stats.facetsCulled;
    } else if (Hidden(t)) {
      ++stats.facetsHidden;
    } else {
      facets[kept++] = t;
    }
  }
  facets.resize(kept);
}

}  // namespace penrelief::mesh
