#include "render/lines/fall_lines.h"

#include <algorithm>
#include <cmath>

namespace penrelief::lines {
namespace {

// Inverts one monotone coordinate curve c(t) = sum N_i(t) cs[i] on [0, count - 3].
std::optional<double> InvertAxis(const std::vector<double>& cs, double target) {
  const int count = static_cast<int>(cs.size());
  const double tMax = count - 3;
  if (!(target >= cs.front() && target <= cs.back())) return std::nullopt;
  double lo = 0.0, hi = tMax;
  double t = (target - cs.front()) / (cs.back() - cs.front()) * tMax;
  for (int it = 0; it < 40; ++it) {
    terrain::SpanBasis b = terrain::CubicBasis(count, t);
    double c = 0.0, dc = 0.0;
    for (int a = 0; a < 4; ++a) {
      c += b.n[a] * cs[b.span + a];
      dc += b.d1[a] * cs[b.span + a];
    }
    double err = c - target;
    if (std::abs(err) < 1e-9 * (1.0 + std::abs(target))) return t;
    (err < 0 ? lo : hi) = t;
    double next = dc > 0 ? t - err / dc : 0.5 * (lo + hi);
    t = next > lo && next < hi ? next : 0.5 * (lo + hi);
  }
  return t;
}

// The unit ground fall direction in parameter units per ground metre.
struct Field {
  glm::dvec2 duv{0.0};
  double xu = 1.0, yv = 1.0;
  bool ok = false;
};

Field FieldAt(const terrain::BSplineSurface& s, glm::dvec2 uv, int sign, double minSlope) {
  Field f;
  if (!(uv.x >= 0 && uv.y >= 0 && uv.x <= s.uMax() && uv.y <= s.vMax())) return f;
  terrain::SurfacePoint sp = s.Evaluate(uv.x, uv.y);
  f.xu = sp.du.x;
  f.yv = sp.dv.y;
  glm::dvec2 g(sp.du.z / f.xu, sp.dv.z / f.yv);
  double slope = glm::length(g);
  if (!(slope >= minSlope) || !std::isfinite(slope)) return f;
  glm::dvec2 dir = -static_cast<double>(sign) * g / slope;
  f.duv = {dir.x / f.xu, dir.y / f.yv};
  f.ok = true;
  return f;
}

}  // namespace

FallSample SampleFall(const terrain::BSplineSurface& s, glm::dvec2 uv) {
  terrain::SurfacePoint sp = s.Evaluate(uv.x, uv.y);
  FallSample f;
  f.p = sp.p;
  f.normal = sp.normal;
  f.gradient = {sp.du.z / sp.du.x, sp.dv.z / sp.dv.y};
  f.slope = glm::length(f.gradient);
  return f;
}

std::optional<glm::dvec2> FastParamsAtXY(const terrain::BSplineSurface& s, glm::dvec2 xy) {
  std::optional<double> u = InvertAxis(s.net().xs, xy.x);
  if (!u) return std::nullopt;
  std::optional<double> v = InvertAxis(s.net().ys, xy.y);
  if (!v) return std::nullopt;
  return glm::dvec2(*u, *v);
}

std::optional<RayHit> RefineRayHit(const terrain::BSplineSurface& s, const glm::dvec3& origin,
                                   const glm::dvec3& dir, double guessT) {
  glm::dvec3 p0 = origin + guessT * dir;
  std::optional<glm::dvec2> uv0 = FastParamsAtXY(s, {p0.x, p0.y});
  if (!uv0) return std::nullopt;
  glm::dvec3 x(uv0->x, uv0->y, guessT);
  for (int it = 0; it < 12; ++it) {
    terrain::SurfacePoint sp = s.Evaluate(x.x, x.y);
    glm::dvec3 F = sp.p - (origin + x.z * dir);
    if (glm::length(F) < 1e-6) {
      if (x.z <= 0) return std::nullopt;
      return RayHit{{x.x, x.y}, x.z};
    }
    glm::dmat3 J(sp.du, sp.dv, -dir);
    double det = glm::determinant(J);
    if (!(std::abs(det) > 1e-300)) return std::nullopt;
    x -= glm::inverse(J) * F;
    if (!(x.x >= 0 && x.y >= 0 && x.x <= s.uMax() && x.y <= s.vMax())) return std::nullopt;
  }
  return std::nullopt;
}

std::optional<glm::dvec2> FallStep(const terrain::BSplineSurface& s, glm::dvec2 uv, int sign,
                                   double& h, const FallStepParams& prm) {
  Field k1 = FieldAt(s, uv, sign, prm.minSlope);
  if (!k1.ok) return std::nullopt;
  h = std::min(h, prm.maxStepM);
  while (h >= prm.minStepM) {
    Field k2 = FieldAt(s, uv + 0.5 * h * k1.duv, sign, prm.minSlope);
    Field k3 = k2.ok ? FieldAt(s, uv + 0.75 * h * k2.duv, sign, prm.minSlope) : Field{};
    if (!k3.ok) {
      h *= 0.25;  // a flat or the edge inside the step: look closer
      continue;
    }
    glm::dvec2 y1 = uv + h * (2.0 / 9.0 * k1.duv + 1.0 / 3.0 * k2.duv + 4.0 / 9.0 * k3.duv);
    Field k4 = FieldAt(s, y1, sign, prm.minSlope);
    if (!k4.ok) {
      h *= 0.25;
      continue;
    }
    glm::dvec2 z1 =
        uv + h * (7.0 / 24.0 * k1.duv + 0.25 * k2.duv + 1.0 / 3.0 * k3.duv + 0.125 * k4.duv);
    glm::dvec2 e = y1 - z1;
    double errM = std::hypot(e.x * k1.xu, e.y * k1.yv);
    double grow = errM > 0 ? 0.9 * std::cbrt(prm.tolM / errM) : 5.0;
    if (errM <= prm.tolM) {
      h = std::min(h * std::clamp(grow, 0.2, 5.0), prm.maxStepM);
      return y1;
    }
    h *= std::clamp(grow, 0.1, 0.9);
  }
  return std::nullopt;
}

}  // namespace penrelief::lines
