#include "render/mesh/raster.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "core/parallel.h"

namespace penrelief::mesh {
namespace {

constexpr double kSubpixel = 256.0;        // fixed-point steps per sample
constexpr double kGuardSamples = 1 << 20;  // screen coordinates are clipped to this band

struct Vertex2 {
  double x, y;  // sample coordinates
};

// Round half away from zero to fixed point (inline; std::llround is a library call).
inline int64_t ToFixed(double v) {
  double s = v * kSubpixel;
  return static_cast<int64_t>(s + (s >= 0.0 ? 0.5 : -0.5));
}

// Affine plane of 1/depth over sample coordinates, from three projected points.
struct DepthPlane {
  double a = 0, b = 0, c = 0;
  double At(double x, double y) const { return a * x + b * y + c; }
};

bool MakeDepthPlane(const Vertex2* p, const double* w, DepthPlane* plane) {
  double det = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
  if (std::abs(det) < 1e-20) return false;
  double dw1 = w[1] - w[0], dw2 = w[2] - w[0];
  plane->a = (dw1 * (p[2].y - p[0].y) - dw2 * (p[1].y - p[0].y)) / det;
  plane->b = (dw2 * (p[1].x - p[0].x) - dw1 * (p[2].x - p[0].x)) / det;
  plane->c = w[0] - plane->a * p[0].x - plane->b * p[0].y;
  return true;
}

class Rasterizer {
 public:
  // Draws rows rowLo..rowHi - 1 of `r` only (a band, one thread each).
  Rasterizer(DepthRaster& r, int rowLo, int rowHi)
      : r_(r), ids_(!r.facet.empty()), rowLo_(rowLo), rowHi_(rowHi) {}

  // Fills one triangle (sample coordinates, each within the guard band).
  void Triangle(Vertex2 v0, Vertex2 v1, Vertex2 v2, const DepthPlane& plane, uint32_t facet) {
    int64_t X[3] = {ToFixed(v0.x), ToFixed(v1.x), ToFixed(v2.x)};
    int64_t Y[3] = {ToFixed(v0.y), ToFixed(v1.y), ToFixed(v2.y)};
    int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
    if (area == 0) return;
    if (area < 0) {
      std::swap(X[1], X[2]);
      std::swap(Y[1], Y[2]);
    }
    int64_t minX = std::min({X[0], X[1], X[2]}), maxX = std::max({X[0], X[1], X[2]});
    int64_t minY = std::min({Y[0], Y[1], Y[2]}), maxY = std::max({Y[0], Y[1], Y[2]});
    const int64_t S = static_cast<int64_t>(kSubpixel), H = S / 2;
    // Sample i has its centre at i * S + H.
    int x0 = static_cast<int>(std::max<int64_t>(0, (minX - H + S - 1) / S));
    int x1 = static_cast<int>(std::min<int64_t>(r_.width - 1, (maxX - H) / S));
    int y0 = static_cast<int>(std::max<int64_t>(0, (minY - H + S - 1) / S));
    int y1 = static_cast<int>(std::min<int64_t>(r_.height - 1, (maxY - H) / S));
    if (maxX - H < 0 || maxY - H < 0 || x0 > x1 || y0 > y1) return;
    // The band: rows before it are stepped over as the loop steps them, so
    // every sample gets the same value whichever band draws it.
    const int skip = std::max(0, rowLo_ - y0);
    y1 = std::min(y1, rowHi_ - 1);
    if (y0 + skip > y1) return;

    int64_t A[3], B[3], C[3];
    for (int e = 0; e < 3; ++e) {
      int a = e, b = (e + 1) % 3;
      int64_t dx = X[b] - X[a], dy = Y[b] - Y[a];
      // E(p) = dx * (py - Ya) - dy * (px - Xa); inside is E >= 0 after the bias.
      A[e] = -dy;
      B[e] = dx;
      C[e] = -dx * Y[a] + dy * X[a];
      // Top-left rule: an edge shared by two facets is owned by exactly one.
      bool owns = dy > 0 || (dy == 0 && dx < 0);
      if (!owns) C[e] -= 1;
    }
    const int64_t px0 = static_cast<int64_t>(x0) * S + H;
    const int64_t stepX[3] = {A[0] * S, A[1] * S, A[2] * S};
    const int64_t stepY[3] = {B[0] * S, B[1] * S, B[2] * S};
    int64_t r0 = A[0] * px0 + B[0] * (static_cast<int64_t>(y0) * S + H) + C[0];
    int64_t r1 = A[1] * px0 + B[1] * (static_cast<int64_t>(y0) * S + H) + C[1];
    int64_t r2 = A[2] * px0 + B[2] * (static_cast<int64_t>(y0) * S + H) + C[2];
    // 1/depth steps by plane.a per sample along a row.
    double wRow = plane.At(x0 + 0.5, y0 + 0.5);
    for (int k = 0; k < skip; ++k) {
      r0 += stepY[0];
      r1 += stepY[1];
      r2 += stepY[2];
      wRow += plane.b;
    }
    y0 += skip;
    float* depthRow = &r_.invDepth[r_.Index(x0, y0)];
    for (int y = y0; y <= y1; ++y) {
      Row(depthRow, x0, y, x1 - x0 + 1, {r0, r1, r2}, stepX, wRow, plane.a, facet);
      r0 += stepY[0];
      r1 += stepY[1];
      r2 += stepY[2];
      wRow += plane.b;
      depthRow += r_.width;
    }
  }

  // Samples x0..x0 + n - 1 of row y (`depth` at x0): edge values `e` and 1/depth
  // `w` at the first, stepping by stepX and `a`.
  void Row(float* depth, int x0, int y, int n, std::array<int64_t, 3> e, const int64_t* stepX,
           double w, double a, uint32_t facet) {
    if (ids_) {
      for (int x = 0; x < n; ++x) {
        if ((e[0] | e[1] | e[2]) >= 0) {
          const float wf = static_cast<float>(w);
          if (wf > depth[x]) {
            depth[x] = wf;
            r_.facet[r_.Index(x0 + x, y)] = facet;
          }
        }
        for (int k = 0; k < 3; ++k) e[k] += stepX[k];
        w += a;
      }
      return;
    }
    // Without ids, the same test as a select: a small facet's samples fall
    // inside and out unpredictably, and branches there mispredict.
    for (int x = 0; x < n; ++x) {
      const float cur = depth[x], wf = static_cast<float>(w);
      depth[x] = (e[0] | e[1] | e[2]) >= 0 ? std::max(cur, wf) : cur;
      for (int k = 0; k < 3; ++k) e[k] += stepX[k];
      w += a;
    }
  }

  // Fills a convex polygon (fan), clipping it to the guard band first if needed.
  void Polygon(const Vertex2* poly, size_t n, const DepthPlane& plane, uint32_t facet) {
    bool needsGuard = false;
    for (size_t i = 0; i < n; ++i)
      if (std::abs(poly[i].x) > kGuardSamples || std::abs(poly[i].y) > kGuardSamples)
        needsGuard = true;
    if (needsGuard) {
      std::vector<Vertex2> clipped = ClipToGuard(std::vector<Vertex2>(poly, poly + n));
      for (size_t i = 1; i + 1 < clipped.size(); ++i)
        Triangle(clipped[0], clipped[i], clipped[i + 1], plane, facet);
      return;
    }
    for (size_t i = 1; i + 1 < n; ++i) Triangle(poly[0], poly[i], poly[i + 1], plane, facet);
  }

 private:
  static std::vector<Vertex2> ClipToGuard(const std::vector<Vertex2>& in) {
    std::vector<Vertex2> poly = in;
    for (int axis = 0; axis < 2; ++axis)
      for (double sign : {1.0, -1.0}) {
        std::vector<Vertex2> out;
        auto coord = [&](const Vertex2& v) { return sign * (axis == 0 ? v.x : v.y); };
        for (size_t i = 0; i < poly.size(); ++i) {
          const Vertex2& a = poly[i];
          const Vertex2& b = poly[(i + 1) % poly.size()];
          double da = kGuardSamples - coord(a), db = kGuardSamples - coord(b);
          if (da >= 0) out.push_back(a);
          if ((da >= 0) != (db >= 0)) {
            double t = da / (da - db);
            out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
          }
        }
        poly.swap(out);
        if (poly.size() < 3) return {};
      }
    return poly;
  }

  DepthRaster& r_;
  bool ids_;
  int rowLo_, rowHi_;
};

// Facets first..end - 1 into rows rowLo..rowHi - 1 of `r`; `proj` holds each
// vertex's sample position and 1/depth (0 behind the near plane).
struct Projected {
  Vertex2 p;
  double w;
};
void RasterizeRows(DepthRaster& r, const SurfaceMesh& mesh, const terrain::Camera& camera,
                   const BigVector<Projected>& proj, int rowLo, int rowHi);

// The first row of each of `bands` bands and the end, with about equal
// vertices in front of the eye in each: a view's facets crowd where the
// terrain is far, so bands of equal height took 55 and 95 ms on Figure 13.
std::vector<int> BandRows(const BigVector<Projected>& proj, int height, size_t bands) {
  if (bands <= 1) return {0, height};
  // before[y]: the vertices above row y.
  std::vector<size_t> before(static_cast<size_t>(height) + 1, 0);
  for (const Projected& v : proj)
    if (v.w > 0 && v.p.y >= 0 && v.p.y < height) ++before[static_cast<size_t>(v.p.y) + 1];
  for (size_t y = 1; y < before.size(); ++y) before[y] += before[y - 1];
  const std::vector<size_t> cut =
      EqualRuns(static_cast<size_t>(height), bands, [&](size_t y) { return before[y]; });
  return std::vector<int>(cut.begin(), cut.end());
}

}  // namespace

glm::dvec3 LightVector(double azimuthDeg, double altitudeDeg) {
  const double d = std::numbers::pi / 180.0;
  double az = azimuthDeg * d, alt = altitudeDeg * d;
  return {std::sin(az) * std::cos(alt), std::cos(az) * std::cos(alt), std::sin(alt)};
}

DepthRaster RasterizeDepth(const SurfaceMesh& mesh, const terrain::Camera& camera, int supersample,
                           bool withFacetIds) {
  DepthRaster r;
  r.supersample = supersample;
  r.width = camera.width() * supersample;
  r.height = camera.height() * supersample;
  r.invDepth.assign(static_cast<size_t>(r.width) * r.height, 0.0f);
  if (withFacetIds) r.facet.assign(r.invDepth.size(), kNoFacet);
  RasterizeDepthInto(r, mesh, camera, StageThreads());
  return r;
}

void RasterizeDepthInto(DepthRaster& r, const SurfaceMesh& mesh, const terrain::Camera& camera) {
  RasterizeDepthInto(r, mesh, camera, 1);
}

void RasterizeDepthInto(DepthRaster& r, const SurfaceMesh& mesh, const terrain::Camera& camera,
                        int threads) {
  if (mesh.Empty()) return;
  const double near = camera.nearM();
  const double ss = r.supersample;
  // Each vertex projected once: sample coordinates and 1/depth (0 behind the near plane).
  BigVector<Projected> proj(mesh.positions.size());
  ForEachChunk(proj.size(), threads, [&](size_t, size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v) {
      terrain::ScreenPoint sp = camera.Project(mesh.positions[v]);
      proj[v] = {{sp.px.x * ss, sp.px.y * ss}, sp.depth > near ? 1.0 / sp.depth : 0.0};
    }
  });
  // Bands of rows, one a thread: each sample sees the facets in the same order on any number.
  const size_t bands = static_cast<size_t>(std::clamp(threads, 1, std::max(1, r.height)));
  const std::vector<int> rows = BandRows(proj, r.height, bands);
  ForEachChunk(bands, static_cast<int>(bands), [&](size_t k, size_t, size_t) {
    RasterizeRows(r, mesh, camera, proj, rows[k], rows[k + 1]);
  });
}

namespace {

void RasterizeRows(DepthRaster& r, const SurfaceMesh& mesh, const terrain::Camera& camera,
                   const BigVector<Projected>& proj, int rowLo, int rowHi) {
  const double near = camera.nearM();
  const double ss = r.supersample;
  // Facets wholly above or below the band (by more than a sample) are left to other bands.
  const double lo = rowLo - 1.0, hi = rowHi + 1.0;
  Rasterizer raster(r, rowLo, rowHi);
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    const Projected &a = proj[t[0]], &b = proj[t[1]], &c = proj[t[2]];
    DepthPlane plane;
    if (a.w > 0 && b.w > 0 && c.w > 0) {
      if ((a.p.x < 0 && b.p.x < 0 && c.p.x < 0) || (a.p.y < 0 && b.p.y < 0 && c.p.y < 0) ||
          (a.p.x > r.width && b.p.x > r.width && c.p.x > r.width) ||
          (a.p.y > r.height && b.p.y > r.height && c.p.y > r.height))
        continue;
      if ((a.p.y < lo && b.p.y < lo && c.p.y < lo) || (a.p.y > hi && b.p.y > hi && c.p.y > hi))
        continue;
      const Vertex2 p[3] = {a.p, b.p, c.p};
      const double w[3] = {a.w, b.w, c.w};
      if (!MakeDepthPlane(p, w, &plane)) continue;
      raster.Polygon(p, 3, plane, static_cast<uint32_t>(f));
      continue;
    }
    if (a.w == 0 && b.w == 0 && c.w == 0) continue;
    // Clip against the near plane in world space (Sutherland-Hodgman on one plane).
    std::vector<glm::dvec3> world;
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3& pa = mesh.positions[t[k]];
      const glm::dvec3& pb = mesh.positions[t[(k + 1) % 3]];
      double da = camera.Depth(pa) - near, db = camera.Depth(pb) - near;
      if (da > 0) world.push_back(pa);
      if ((da > 0) != (db > 0)) world.push_back(pa + (pb - pa) * (da / (da - db)));
    }
    if (world.size() < 3) continue;
    std::vector<Vertex2> poly;
    std::vector<double> ws;
    for (const glm::dvec3& p : world) {
      terrain::ScreenPoint sp = camera.Project(p);
      poly.push_back({sp.px.x * ss, sp.px.y * ss});
      ws.push_back(1.0 / std::max(sp.depth, near));
    }
    if (!MakeDepthPlane(poly.data(), ws.data(), &plane)) continue;
    raster.Polygon(poly.data(), poly.size(), plane, static_cast<uint32_t>(f));
  }
}

}  // namespace

size_t CoveredPixels(const DepthRaster& raster) {
  const int ss = raster.supersample;
  size_t covered = 0;
  for (int py = 0; py < raster.height / ss; ++py)
    for (int px = 0; px < raster.width / ss; ++px) {
      bool any = false;
      for (int dy = 0; dy < ss && !any; ++dy)
        for (int dx = 0; dx < ss && !any; ++dx)
          any = raster.invDepth[raster.Index(px * ss + dx, py * ss + dy)] > 0.0f;
      covered += any;
    }
  return covered;
}

Image ShadeMesh(const SurfaceMesh& mesh, const DepthRaster& raster, double lightAzimuthDeg,
                double lightAltitudeDeg) {
  const int ss = raster.supersample;
  const int w = raster.width / ss, h = raster.height / ss;
  Image img(w, h, 1, 255);
  glm::dvec3 light = LightVector(lightAzimuthDeg, lightAltitudeDeg);
  std::vector<float> shade(mesh.triangles.size(), -1.0f);
  for (int py = 0; py < h; ++py)
    for (int px = 0; px < w; ++px) {
      double sum = 0.0;
      for (int dy = 0; dy < ss; ++dy)
        for (int dx = 0; dx < ss; ++dx) {
          uint32_t f = raster.facet[raster.Index(px * ss + dx, py * ss + dy)];
          if (f == kNoFacet) {
            sum += 255.0;
            continue;
          }
          if (shade[f] < 0) {
            glm::dvec3 n = FacetCross(mesh, f);
            double len = glm::length(n);
            double lambert = len > 0 ? std::max(0.0, glm::dot(n / len, light)) : 0.0;
            shade[f] = static_cast<float>(30.0 + 200.0 * lambert);
          }
          sum += shade[f];
        }
      img.at(px, py)[0] = static_cast<uint8_t>(std::lround(sum / (ss * ss)));
    }
  return img;
}

}  // namespace penrelief::mesh
