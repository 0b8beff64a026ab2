#include "render/terrain/bspline.h"

#include <algorithm>
#include <cmath>

namespace penrelief::terrain {
namespace {

// Knot k of the clamped uniform cubic knot vector for `count` control points:
// four knots at 0, then 1, 2, ..., count - 4, then four at count - 3.
inline double Knot(int count, int k) {
  return std::clamp(k - 3, 0, count - 3);
}

// The general Cox-de Boor recurrence with derivatives (Piegl and Tiller A2.3)
// for degree 3 on knot span [Knot(i), Knot(i + 1)), i = span + 3.
SpanBasis GeneralBasis(int count, int span, double t) {
  constexpr int p = 3;
  const int i = span + p;
  double ndu[p + 1][p + 1];
  double left[p + 1], right[p + 1];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = t - Knot(count, i + 1 - j);
    right[j] = Knot(count, i + j) - t;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  SpanBasis b;
  b.span = span;
  double ders[3][p + 1];
  for (int j = 0; j <= p; ++j) ders[0][j] = ndu[j][p];
  double a[2][p + 1];
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= 2; ++k) {
      double d = 0.0;
      int rk = r - k, pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      int j1 = rk >= -1 ? 1 : -rk;
      int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      ders[k][r] = d;
      std::swap(s1, s2);
    }
  }
  for (int j = 0; j <= p; ++j) {
    b.n[j] = ders[0][j];
    b.d1[j] = ders[1][j] * p;
    b.d2[j] = ders[2][j] * p * (p - 1);
  }
  return b;
}

// Away from the clamped ends every span has the same uniform basis.
SpanBasis UniformBasis(int span, double s) {
  SpanBasis b;
  b.span = span;
  double s2 = s * s, s3 = s2 * s, m = 1.0 - s;
  b.n = {m * m * m / 6.0, (3 * s3 - 6 * s2 + 4) / 6.0, (-3 * s3 + 3 * s2 + 3 * s + 1) / 6.0,
         s3 / 6.0};
  b.d1 = {-m * m / 2.0, (3 * s2 - 4 * s) / 2.0, (-3 * s2 + 2 * s + 1) / 2.0, s2 / 2.0};
  b.d2 = {m, 3 * s - 2, -3 * s + 1, s};
  return b;
}

// The net over one span weighted by the bases in u and v: x, y and z with their first
// partials, or (kSecond) their second partials.
struct SpanSums {
  double x = 0, xu = 0, xuu = 0, y = 0, yv = 0, yvv = 0;
  double z = 0, zu = 0, zv = 0, zuu = 0, zuv = 0, zvv = 0;
};
template <bool kSecond>
SpanSums SumSpan(const ControlNet& net, const SpanBasis& bu, const SpanBasis& bv) {
  SpanSums s;
  for (int a = 0; a < 4; ++a) {
    if constexpr (kSecond) {
      s.xuu += bu.d2[a] * net.xs[bu.span + a];
      s.yvv += bv.d2[a] * net.ys[bv.span + a];
    } else {
      s.x += bu.n[a] * net.xs[bu.span + a];
      s.xu += bu.d1[a] * net.xs[bu.span + a];
      s.y += bv.n[a] * net.ys[bv.span + a];
      s.yv += bv.d1[a] * net.ys[bv.span + a];
    }
  }
  for (int b = 0; b < 4; ++b) {
    // Row b of the span, weighted by the u basis.
    const double* row = &net.z[static_cast<size_t>(bv.span + b) * net.nx() + bu.span];
    double q = 0, qu = 0, quu = 0;
    for (int a = 0; a < 4; ++a) {
      q += bu.n[a] * row[a];
      qu += bu.d1[a] * row[a];
      if constexpr (kSecond) quu += bu.d2[a] * row[a];
    }
    if constexpr (kSecond) {
      s.zuu += bv.n[b] * quu;
      s.zuv += bv.d1[b] * qu;
      s.zvv += bv.d2[b] * q;
    } else {
      s.z += bv.n[b] * q;
      s.zu += bv.n[b] * qu;
      s.zv += bv.d1[b] * q;
    }
  }
  return s;
}

}  // namespace

SpanBasis CubicBasis(int count, double t) {
  const double tMax = count - 3;
  t = std::clamp(t, 0.0, tMax);
  int span = std::min(static_cast<int>(std::floor(t)), count - 4);
  // Spans 2 .. count - 6 see only uniformly spaced knots.
  if (span >= 2 && span <= count - 6) return UniformBasis(span, t - span);
  return GeneralBasis(count, span, t);
}

ControlNet NetFromGrid(const ControlGrid& grid, glm::dvec2 originXY, double verticalExaggeration) {
  ControlNet net;
  net.xs.resize(grid.nx);
  net.ys.resize(grid.ny);
  for (int i = 0; i < grid.nx; ++i) net.xs[i] = grid.NodeX(i) - originXY.x;
  for (int j = 0; j < grid.ny; ++j) net.ys[j] = grid.NodeY(j) - originXY.y;
  net.z.resize(grid.z.size());
  for (size_t k = 0; k < grid.z.size(); ++k) net.z[k] = grid.z[k] * verticalExaggeration;
  return net;
}

BSplineSurface::BSplineSurface(ControlNet net) : net_(std::move(net)) {}

SurfacePoint BSplineSurface::Combine(const SpanBasis& bu, const SpanBasis& bv) const {
  const SpanSums s = SumSpan<false>(net_, bu, bv);
  SurfacePoint sp;
  sp.p = {s.x, s.y, s.z};
  sp.du = {s.xu, 0.0, s.zu};
  sp.dv = {0.0, s.yv, s.zv};
  sp.normal = NormalFromPartials(sp.du, sp.dv);
  return sp;
}

glm::dvec3 BSplineSurface::Position(double u, double v) const {
  return Combine(CubicBasis(net_.nx(), u), CubicBasis(net_.ny(), v)).p;
}

SurfacePoint BSplineSurface::Evaluate(double u, double v) const {
  return Combine(CubicBasis(net_.nx(), u), CubicBasis(net_.ny(), v));
}

SurfaceSecond BSplineSurface::EvaluateSecond(double u, double v) const {
  const SpanSums s = SumSpan<true>(net_, CubicBasis(net_.nx(), u), CubicBasis(net_.ny(), v));
  SurfaceSecond d;
  d.duu = {s.xuu, 0.0, s.zuu};
  d.duv = {0.0, 0.0, s.zuv};
  d.dvv = {0.0, s.yvv, s.zvv};
  return d;
}

void BSplineSurface::EvaluateGrid(std::span<const double> us, std::span<const double> vs,
                                  std::span<SurfacePoint> out) const {
  const int nx = net_.nx();
  std::vector<SpanBasis> bus(us.size());
  std::vector<double> xs(us.size()), xus(us.size());
  for (size_t i = 0; i < us.size(); ++i) {
    bus[i] = CubicBasis(nx, us[i]);
    double x = 0, xu = 0;
    for (int a = 0; a < 4; ++a) {
      x += bus[i].n[a] * net_.xs[bus[i].span + a];
      xu += bus[i].d1[a] * net_.xs[bus[i].span + a];
    }
    xs[i] = x;
    xus[i] = xu;
  }
  int lo = nx, hi = -1;
  for (const SpanBasis& b : bus) lo = std::min(lo, b.span), hi = std::max(hi, b.span + 3);
  // One curve in u per v: the four control rows collapsed (values and v-derivative).
  std::vector<double> q(std::max(0, hi - lo + 1)), qv(q.size());
  for (size_t j = 0; j < vs.size(); ++j) {
    SpanBasis bv = CubicBasis(net_.ny(), vs[j]);
    double y = 0, yv = 0;
    for (int b = 0; b < 4; ++b) {
      y += bv.n[b] * net_.ys[bv.span + b];
      yv += bv.d1[b] * net_.ys[bv.span + b];
    }
    std::fill(q.begin(), q.end(), 0.0);
    std::fill(qv.begin(), qv.end(), 0.0);
    for (int b = 0; b < 4; ++b) {
      const double* row = &net_.z[static_cast<size_t>(bv.span + b) * nx];
      for (int a = lo; a <= hi; ++a) {
        q[a - lo] += bv.n[b] * row[a];
        qv[a - lo] += bv.d1[b] * row[a];
      }
    }
    for (size_t i = 0; i < us.size(); ++i) {
      const SpanBasis& bu = bus[i];
      const int o = bu.span - lo;
      double z = 0, zu = 0, zv = 0;
      for (int a = 0; a < 4; ++a) {
        z += bu.n[a] * q[o + a];
        zu += bu.d1[a] * q[o + a];
        zv += bu.n[a] * qv[o + a];
      }
      SurfacePoint& sp = out[j * us.size() + i];
      sp.p = {xs[i], y, z};
      sp.du = {xus[i], 0.0, zu};
      sp.dv = {0.0, yv, zv};
      sp.normal = NormalFromPartials(sp.du, sp.dv);
    }
  }
}

std::array<glm::dvec3, 16> BSplineSurface::PatchHull(int pu, int pv) const {
  std::array<glm::dvec3, 16> hull;
  for (int b = 0; b < 4; ++b)
    for (int a = 0; a < 4; ++a)
      hull[b * 4 + a] = {net_.xs[pu + a], net_.ys[pv + b],
                         net_.z[static_cast<size_t>(pv + b) * net_.nx() + pu + a]};
  return hull;
}

}  // namespace penrelief::terrain
