#include "render/mesh/occluder.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace penrelief::mesh {

terrain::Camera HalfCamera(const terrain::Camera& camera) {
  terrain::ViewParams half = camera.params();
  half.widthPx = std::max(1, half.widthPx / 2);
  half.heightPx = std::max(1, half.heightPx / 2);
  return terrain::Camera(half, camera.originXY());
}

SidewaysBend SidewaysBendOf(const terrain::ControlNet& net, int i0, int i1, int j0, int j1) {
  double bx = 0.0, by = 0.0, slope = 0.0;
  for (int i = i0 + 1; i < i1; ++i)
    bx = std::max(bx, std::abs(net.xs[i - 1] - 2 * net.xs[i] + net.xs[i + 1]));
  for (int j = j0 + 1; j < j1; ++j)
    by = std::max(by, std::abs(net.ys[j - 1] - 2 * net.ys[j] + net.ys[j + 1]));
  if (bx == 0.0 && by == 0.0) return {};
  const int nx = net.nx();
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const double z = net.z[static_cast<size_t>(j) * nx + i];
      if (i < i1)
        slope = std::max(slope, std::abs(net.z[static_cast<size_t>(j) * nx + i + 1] - z) /
                                    (net.xs[i + 1] - net.xs[i]));
      if (j < j1)
        slope = std::max(slope, std::abs(net.z[static_cast<size_t>(j + 1) * nx + i] - z) /
                                    (net.ys[j + 1] - net.ys[j]));
    }
  return {slope * bx, slope * by};
}

void AddOccluderFacets(const std::array<glm::dvec3, 9>& samples, double zBelow,
                       SurfaceMesh& occluder) {
  uint32_t base = static_cast<uint32_t>(occluder.positions.size());
  for (const glm::dvec3& p : samples) occluder.positions.push_back(p - glm::dvec3(0, 0, zBelow));
  for (uint32_t b = 0; b < 2; ++b)
    for (uint32_t a = 0; a < 2; ++a) {
      uint32_t i = base + b * 3 + a;
      occluder.triangles.push_back({i, i + 1, i + 4});
      occluder.triangles.push_back({i, i + 4, i + 3});
    }
}

int OccluderBlocks::BlockOf(double sample) const {
  return static_cast<int>(std::floor(std::clamp(sample, -8.0, 1e8))) / side;
}

bool OccluderBlocks::Hides(const terrain::Box2& box, double nearest, bool wholly) const {
  if (farthest.empty()) return false;
  int x0 = BlockOf(box.min.x) - 1, y0 = BlockOf(box.min.y) - 1;
  int x1 = BlockOf(box.max.x) + 1, y1 = BlockOf(box.max.y) + 1;
  if (wholly && (x0 < 0 || y0 < 0 || x1 >= bw || y1 >= bh)) return false;
  x0 = std::max(0, x0), y0 = std::max(0, y0), x1 = std::min(bw - 1, x1), y1 = std::min(bh - 1, y1);
  if (x0 > x1 || y0 > y1) return false;
  const double need = (1.0 + 1e-6) / nearest;  // occluder inverse depth must exceed this
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      if (!(farthest[static_cast<size_t>(y) * bw + x] > need)) return false;
  return true;
}

OccluderBlocks BlocksOf(const DepthRaster& r, int samplesPerBlock) {
  OccluderBlocks ob;
  ob.side = samplesPerBlock;
  ob.bw = (r.width + samplesPerBlock - 1) / samplesPerBlock;
  ob.bh = (r.height + samplesPerBlock - 1) / samplesPerBlock;
  ob.farthest.assign(static_cast<size_t>(ob.bw) * ob.bh, std::numeric_limits<float>::max());
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      float& f =
          ob.farthest[static_cast<size_t>(y / samplesPerBlock) * ob.bw + x / samplesPerBlock];
      f = std::min(f, r.invDepth[r.Index(x, y)]);
    }
  return ob;
}

// A piece is hidden when every occluder block under its samples' screen box
// is nearer than its nearest sample. An estimate for the facet density only
// (the error bound still holds over the whole patch); pieces off the image
// count as seen, since facets there are culled later anyway.
double VisibleShare(const OccluderBlocks& ob, const terrain::BSplineSurface& surface, int pu,
                    int pv, double nearM, const terrain::Camera& halfCam) {
  constexpr int n = kPartialSide + 1;
  glm::dvec2 px[n][n];
  double depth[n][n];
  for (int b = 0; b < n; ++b)
    for (int a = 0; a < n; ++a) {
      terrain::ScreenPoint sp = halfCam.Project(surface.Position(
          pu + static_cast<double>(a) / kPartialSide, pv + static_cast<double>(b) / kPartialSide));
      if (!(sp.depth > nearM)) return 1.0;
      px[a][b] = sp.px;
      depth[a][b] = sp.depth;
    }
  double total = 0.0, seen = 0.0;
  for (int b = 0; b < kPartialSide; ++b)
    for (int a = 0; a < kPartialSide; ++a) {
      const glm::dvec2 d1 = px[a + 1][b + 1] - px[a][b], d2 = px[a][b + 1] - px[a + 1][b];
      const double area = 0.5 * std::abs(d1.x * d2.y - d1.y * d2.x);
      total += area;
      terrain::Box2 box;
      double nearest = std::numeric_limits<double>::infinity();
      for (int db = 0; db < 2; ++db)
        for (int da = 0; da < 2; ++da) {
          box.Extend(px[a + da][b + db]);
          nearest = std::min(nearest, depth[a + da][b + db]);
        }
      int x0 = ob.BlockOf(box.min.x), y0 = ob.BlockOf(box.min.y);
      int x1 = ob.BlockOf(box.max.x), y1 = ob.BlockOf(box.max.y);
      if (box.min.x < 0 || box.min.y < 0 || x1 >= ob.bw || y1 >= ob.bh) {
        seen += area;
        continue;
      }
      const double need = (1.0 + 1e-6) / nearest;
      bool hidden = true;
      for (int y = y0; y <= y1 && hidden; ++y)
        for (int x = x0; x <= x1 && hidden; ++x)
          hidden = ob.farthest[static_cast<size_t>(y) * ob.bw + x] > need;
      if (!hidden) seen += area;
    }
  return total > 0.0 ? seen / total : 1.0;
}

}  // namespace penrelief::mesh
