#include "render/mesh/mesh_metrics.h"

#include <cmath>
#include <numbers>

namespace penrelief::mesh {
namespace {

bool InImage(const terrain::Camera& cam, const terrain::ScreenPoint& s) {
  return s.depth > cam.nearM() && s.px.x >= 0 && s.px.y >= 0 && s.px.x <= cam.width() &&
         s.px.y <= cam.height();
}

double EdgeAngleDeg(const SurfaceMesh& mesh, const MeshEdge& e) {
  glm::dvec3 d = mesh.positions[e.v[1]] - mesh.positions[e.v[0]];
  double a = std::atan2(d.y, d.x) * 180.0 / std::numbers::pi;
  if (a < 0) a += 180.0;
  if (a >= 180.0) a -= 180.0;
  return a;
}

// The surface point with the TIN point's x and y, by Newton's method from the
// TIN point's own parameters (x depends on u alone, y on v alone): on a
// graded net, or at a clamped end, those parameters lie beside it.
glm::dvec3 SurfaceAbove(const terrain::BSplineSurface& surface, const glm::dvec3& tinPoint,
                        glm::dvec2 uv) {
  for (int it = 0; it < 4; ++it) {
    const terrain::SurfacePoint sp = surface.Evaluate(uv.x, uv.y);
    const glm::dvec2 step((sp.p.x - tinPoint.x) / sp.du.x, (sp.p.y - tinPoint.y) / sp.dv.y);
    if (!(std::abs(step.x) + std::abs(step.y) > 1e-12)) return sp.p;
    uv = glm::clamp(uv - step, glm::dvec2(0.0), glm::dvec2(surface.uMax(), surface.vMax()));
  }
  return surface.Position(uv.x, uv.y);
}

}  // namespace

TessellationError MeasureTessellationError(const SurfaceMesh& mesh,
                                           const terrain::BSplineSurface& surface,
                                           const terrain::Camera& camera, const DepthRaster* seen) {
  std::vector<uint8_t> counts;
  if (seen) {
    counts.assign(mesh.FacetCount(), 0);
    for (uint32_t f : seen->facet)
      if (f != kNoFacet) counts[f] = 1;
  }
  TessellationError err;
  double sum = 0.0;
  auto sample = [&](const glm::dvec3& tinPoint, const glm::dvec2& uv) {
    terrain::ScreenPoint a = camera.Project(tinPoint);
    if (!InImage(camera, a)) return;
    terrain::ScreenPoint b = camera.Project(SurfaceAbove(surface, tinPoint, uv));
    if (b.depth <= camera.nearM()) return;
    double d = glm::length(a.px - b.px);
    err.maxPx = std::max(err.maxPx, d);
    sum += d;
    ++err.samples;
  };
  for (size_t f = 0; f < mesh.FacetCount(); ++f) {
    if (seen && !counts[f]) continue;
    const auto& t = mesh.triangles[f];
    glm::dvec3 p = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    glm::dvec2 uv = (mesh.uvs[t[0]] + mesh.uvs[t[1]] + mesh.uvs[t[2]]) / 3.0;
    sample(p, uv);
  }
  for (const MeshEdge& e : mesh.edges) {
    if (seen && !counts[e.f[0]] && (e.f[1] == kNoFacet || !counts[e.f[1]])) continue;
    glm::dvec3 p = 0.5 * (mesh.positions[e.v[0]] + mesh.positions[e.v[1]]);
    glm::dvec2 uv = 0.5 * (mesh.uvs[e.v[0]] + mesh.uvs[e.v[1]]);
    sample(p, uv);
  }
  err.meanPx = err.samples ? sum / err.samples : 0.0;
  return err;
}

ViewMeasure MeasureMeshInView(const SurfaceMesh& mesh, const terrain::BSplineSurface* surface,
                              const terrain::Camera& camera) {
  ViewMeasure m;
  m.facets = mesh.FacetCount();
  if (mesh.Empty()) return m;
  DepthRaster seen = RasterizeDepth(mesh, camera, 1, true);
  m.coveredPixels = CoveredPixels(seen);
  if (surface) m.seenError = MeasureTessellationError(mesh, *surface, camera, &seen);
  return m;
}

DirectionHistogram EdgeDirectionHistogram(const SurfaceMesh& mesh) {
  DirectionHistogram h{};
  for (const MeshEdge& e : mesh.edges) {
    int bin = static_cast<int>(EdgeAngleDeg(mesh, e) / 15.0);
    h[std::min(bin, 11)]++;
  }
  return h;
}

double DiagonalBalance(const SurfaceMesh& mesh) {
  size_t ne = 0, nw = 0;
  for (const MeshEdge& e : mesh.edges) {
    double a = EdgeAngleDeg(mesh, e);
    if (a > 5.0 && a < 85.0)
      ++ne;
    else if (a > 95.0 && a < 175.0)
      ++nw;
  }
  return ne + nw ? static_cast<double>(ne) / static_cast<double>(ne + nw) : 0.5;
}

DrainageDirectionError MeasureDrainageDirections(const SurfaceMesh& mesh,
                                                 const BigVector<uint32_t>& sinks) {
  DrainageDirectionError r;
  double sum = 0, sum2 = 0;
  size_t snapped = 0;
  for (size_t v = 0; v < sinks.size(); ++v) {
    if (sinks[v] == UINT32_MAX) continue;
    glm::dvec3 d = mesh.positions[sinks[v]] - mesh.positions[v];
    glm::dvec2 down(mesh.normals[v].x,
                    mesh.normals[v].y);  // downhill is the normal's horizontal part
    if (glm::length(down) < 1e-9 || glm::length(glm::dvec2(d)) < 1e-12) continue;
    double a = std::atan2(d.y, d.x), g = std::atan2(down.y, down.x);
    double diff = std::remainder(a - g, 2 * std::numbers::pi) * 180.0 / std::numbers::pi;
    sum += diff;
    sum2 += diff * diff;
    r.maxAbsDeg = std::max(r.maxAbsDeg, std::abs(diff));
    double deg = a * 180.0 / std::numbers::pi;
    double off = std::abs(std::remainder(deg, 45.0));
    snapped += off < 2.0;
    ++r.edges;
  }
  if (r.edges) {
    r.meanSignedDeg = sum / static_cast<double>(r.edges);
    r.rmsDeg = std::sqrt(sum2 / static_cast<double>(r.edges));
    r.snappedShare = static_cast<double>(snapped) / static_cast<double>(r.edges);
  }
  return r;
}

}  // namespace penrelief::mesh
