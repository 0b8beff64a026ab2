#include "render/raster.h"

#include <algorithm>
#include <cmath>

namespace penrelief {
namespace {

constexpr double kSubpixel = 256.0;        // fixed-point steps per sample
constexpr double kGuardSamples = 1 << 20;  // screen coordinates are clipped to this band

struct Vertex2 {
  double x, y;  // sample coordinates
};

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
  explicit Rasterizer(DepthRaster& r) : r_(r) {}

  // Fills one triangle (sample coordinates, each within the guard band).
  void Triangle(Vertex2 v0, Vertex2 v1, Vertex2 v2, const DepthPlane& plane, uint32_t facet) {
    int64_t X[3] = {std::llround(v0.x * kSubpixel), std::llround(v1.x * kSubpixel),
                    std::llround(v2.x * kSubpixel)};
    int64_t Y[3] = {std::llround(v0.y * kSubpixel), std::llround(v1.y * kSubpixel),
                    std::llround(v2.y * kSubpixel)};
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
    for (int y = y0; y <= y1; ++y) {
      const int64_t py = static_cast<int64_t>(y) * S + H;
      int64_t e0 = A[0] * px0 + B[0] * py + C[0];
      int64_t e1 = A[1] * px0 + B[1] * py + C[1];
      int64_t e2 = A[2] * px0 + B[2] * py + C[2];
      const double sy = y + 0.5;
      for (int x = x0; x <= x1; ++x) {
        if ((e0 | e1 | e2) >= 0) {
          size_t k = r_.Index(x, y);
          float w = static_cast<float>(plane.At(x + 0.5, sy));
          if (w > r_.invDepth[k]) {
            r_.invDepth[k] = w;
            r_.facet[k] = facet;
          }
        }
        e0 += A[0] * S;
        e1 += A[1] * S;
        e2 += A[2] * S;
      }
    }
  }

  // Fills a convex polygon (fan), clipping it to the guard band first if needed.
  void Polygon(std::vector<Vertex2> poly, const DepthPlane& plane, uint32_t facet) {
    bool needsGuard = false;
    for (const Vertex2& v : poly)
      if (std::abs(v.x) > kGuardSamples || std::abs(v.y) > kGuardSamples) needsGuard = true;
    if (needsGuard) poly = ClipToGuard(poly);
    for (size_t i = 1; i + 1 < poly.size(); ++i)
      Triangle(poly[0], poly[i], poly[i + 1], plane, facet);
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
};

}  // namespace

glm::dvec3 LightVector(double azimuthDeg, double altitudeDeg) {
  const double d = 3.14159265358979323846 / 180.0;
  double az = azimuthDeg * d, alt = altitudeDeg * d;
  return {std::sin(az) * std::cos(alt), std::cos(az) * std::cos(alt), std::sin(alt)};
}

DepthRaster RasterizeDepth(const SurfaceMesh& mesh, const Camera& camera, int supersample) {
  DepthRaster r;
  r.supersample = supersample;
  r.width = camera.width() * supersample;
  r.height = camera.height() * supersample;
  r.invDepth.assign(static_cast<size_t>(r.width) * r.height, 0.0f);
  r.facet.assign(r.invDepth.size(), kNoFacet);
  if (mesh.Empty()) return r;

  const double near = camera.nearM();
  BigVector<ScreenPoint> proj(mesh.positions.size());
  for (size_t v = 0; v < proj.size(); ++v) proj[v] = camera.Project(mesh.positions[v]);

  Rasterizer raster(r);
  const double ss = supersample;
  std::vector<Vertex2> poly;
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    const ScreenPoint* s[3] = {&proj[t[0]], &proj[t[1]], &proj[t[2]]};
    int behind = (s[0]->depth <= near) + (s[1]->depth <= near) + (s[2]->depth <= near);
    if (behind == 3) continue;
    DepthPlane plane;
    if (behind == 0) {
      Vertex2 p[3];
      double w[3];
      for (int k = 0; k < 3; ++k) {
        p[k] = {s[k]->px.x * ss, s[k]->px.y * ss};
        w[k] = 1.0 / s[k]->depth;
      }
      if (std::max({p[0].x, p[1].x, p[2].x}) < 0 || std::max({p[0].y, p[1].y, p[2].y}) < 0 ||
          std::min({p[0].x, p[1].x, p[2].x}) > r.width ||
          std::min({p[0].y, p[1].y, p[2].y}) > r.height)
        continue;
      if (!MakeDepthPlane(p, w, &plane)) continue;
      poly.assign(p, p + 3);
      raster.Polygon(poly, plane, static_cast<uint32_t>(f));
      continue;
    }
    // Clip against the near plane in world space (Sutherland-Hodgman on one plane).
    std::vector<glm::dvec3> world;
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3& a = mesh.positions[t[k]];
      const glm::dvec3& b = mesh.positions[t[(k + 1) % 3]];
      double da = s[k]->depth - near, db = s[(k + 1) % 3]->depth - near;
      if (da > 0) world.push_back(a);
      if ((da > 0) != (db > 0)) world.push_back(a + (b - a) * (da / (da - db)));
    }
    if (world.size() < 3) continue;
    poly.clear();
    std::vector<double> ws;
    for (const glm::dvec3& p : world) {
      ScreenPoint sp = camera.Project(p);
      double depth = std::max(sp.depth, near);
      poly.push_back({sp.px.x * ss, sp.px.y * ss});
      ws.push_back(1.0 / depth);
    }
    if (!MakeDepthPlane(poly.data(), ws.data(), &plane)) continue;
    raster.Polygon(poly, plane, static_cast<uint32_t>(f));
  }
  return r;
}

size_t CoveredPixels(const DepthRaster& raster) {
  const int ss = raster.supersample;
  size_t covered = 0;
  for (int py = 0; py < raster.height / ss; ++py)
    for (int px = 0; px < raster.width / ss; ++px) {
      bool any = false;
      for (int dy = 0; dy < ss && !any; ++dy)
        for (int dx = 0; dx < ss && !any; ++dx)
          any = raster.facet[raster.Index(px * ss + dx, py * ss + dy)] != kNoFacet;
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

}  // namespace penrelief
