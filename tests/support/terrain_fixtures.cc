#include "tests/support/terrain_fixtures.h"

#include <cmath>
#include <optional>

#include "render/lines/fall_lines.h"

namespace penrelief::test {

double Gauss(double x, double y, double cx, double cy, double h, double sigma) {
  return h * std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (2 * sigma * sigma));
}

bool HiddenByTerrain(const terrain::BSplineSurface& s, const terrain::Camera& cam,
                     const glm::dvec3& p, double raisePx, double marginM, double stepM) {
  const glm::dvec3 e =
      cam.eye() + glm::dvec3(0, 0, raisePx * glm::distance(cam.eye(), p) / cam.focalPx());
  const double dist = glm::distance(e, p);
  for (double t = 5.0; t < dist - marginM; t += stepM) {
    const glm::dvec3 q = e + (p - e) * (t / dist);
    const std::optional<glm::dvec2> uv = lines::FastParamsAtXY(s, {q.x, q.y});
    if (uv && s.Position(uv->x, uv->y).z > q.z + 0.5) return true;
  }
  return false;
}

}  // namespace penrelief::test
