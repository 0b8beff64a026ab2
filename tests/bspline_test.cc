// The B-spline surface against analytic cases and an independent de Boor evaluation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "render/terrain/bspline.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

// Clamped uniform cubic knots built independently of the library: 0,0,0,0,1,..,m,m,m,m.
std::vector<double> Knots(int n) {
  std::vector<double> t;
  for (int i = 0; i < 4; ++i) t.push_back(0);
  for (int i = 1; i <= n - 4; ++i) t.push_back(i);
  for (int i = 0; i < 4; ++i) t.push_back(n - 3);
  return t;
}

// de Boor's algorithm (the triangular scheme of repeated knot insertion).
double DeBoor(const std::vector<double>& c, double x) {
  const int p = 3, n = static_cast<int>(c.size());
  std::vector<double> t = Knots(n);
  int k = p;
  while (k < n - 1 && x >= t[k + 1]) ++k;
  double d[4];
  for (int j = 0; j <= p; ++j) d[j] = c[j + k - p];
  for (int r = 1; r <= p; ++r)
    for (int j = p; j >= r; --j) {
      double alpha = (x - t[j + k - p]) / (t[j + 1 + k - r] - t[j + k - p]);
      d[j] = (1 - alpha) * d[j - 1] + alpha * d[j];
    }
  return d[p];
}

// Tensor-product de Boor: curves in u along every control row, then one in v.
glm::dvec3 DeBoorSurface(const terrain::ControlNet& net, double u, double v) {
  std::vector<double> col;
  for (int j = 0; j < net.ny(); ++j) {
    std::vector<double> row(net.z.begin() + j * net.nx(), net.z.begin() + (j + 1) * net.nx());
    col.push_back(DeBoor(row, u));
  }
  return {DeBoor(net.xs, u), DeBoor(net.ys, v), DeBoor(col, v)};
}

terrain::ControlNet RandomNet(int nx, int ny, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> z(500.0, 2500.0);
  terrain::ControlNet net;
  for (int i = 0; i < nx; ++i) net.xs.push_back(330000.0 + 50.0 * i);
  for (int j = 0; j < ny; ++j) net.ys.push_back(4116000.0 + 50.0 * j);
  for (int k = 0; k < nx * ny; ++k) net.z.push_back(z(rng));
  return net;
}

double RelErr(const glm::dvec3& a, const glm::dvec3& b) {
  return glm::length(a - b) / std::max(1.0, glm::length(b));
}

TEST(BSpline, PartitionOfUnityForEveryGridSize) {
  std::mt19937 rng(7);
  for (int n : {4, 5, 6, 7, 8, 11, 50}) {
    std::uniform_real_distribution<double> t(0.0, n - 3.0);
    for (int k = 0; k < 200; ++k) {
      terrain::SpanBasis b = terrain::CubicBasis(n, t(rng));
      double s0 = 0, s1 = 0, s2 = 0;
      for (int a = 0; a < 4; ++a) {
        EXPECT_GE(b.n[a], -1e-15);
        s0 += b.n[a];
        s1 += b.d1[a];
        s2 += b.d2[a];
      }
      EXPECT_NEAR(s0, 1.0, 1e-14) << "n=" << n;
      EXPECT_NEAR(s1, 0.0, 1e-12) << "n=" << n;
      EXPECT_NEAR(s2, 0.0, 1e-11) << "n=" << n;
    }
  }
}

TEST(BSpline, AgreesWithDeBoorAtRandomParameters) {
  for (auto [nx, ny] : {std::pair{4, 4}, std::pair{5, 9}, std::pair{12, 7}, std::pair{40, 33}}) {
    terrain::ControlNet net = RandomNet(nx, ny, static_cast<uint32_t>(nx * 100 + ny));
    terrain::BSplineSurface s(net);
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(0.0, s.uMax()), v(0.0, s.vMax());
    for (int k = 0; k < 1000; ++k) {
      double uu = u(rng), vv = v(rng);
      EXPECT_LT(RelErr(s.Position(uu, vv), DeBoorSurface(net, uu, vv)), 1e-9)
          << nx << "x" << ny << " at " << uu << "," << vv;
    }
    // The parameter domain's ends and knots themselves.
    for (double uu : {0.0, 1.0, s.uMax() - 1.0, s.uMax()})
      for (double vv : {0.0, 1.0, s.vMax()})
        EXPECT_LT(RelErr(s.Position(uu, vv), DeBoorSurface(net, uu, vv)), 1e-9);
  }
}

TEST(BSpline, DerivativesMatchFiniteDifferences) {
  terrain::ControlNet net = RandomNet(9, 8, 3);
  terrain::BSplineSurface s(net);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.01, s.uMax() - 0.01), v(0.01, s.vMax() - 0.01);
  const double h = 1e-6;
  for (int k = 0; k < 200; ++k) {
    double uu = u(rng), vv = v(rng);
    terrain::SurfacePoint p = s.Evaluate(uu, vv);
    glm::dvec3 du = (s.Position(uu + h, vv) - s.Position(uu - h, vv)) / (2 * h);
    glm::dvec3 dv = (s.Position(uu, vv + h) - s.Position(uu, vv - h)) / (2 * h);
    EXPECT_LT(glm::length(p.du - du), 1e-4 * std::max(1.0, glm::length(du)));
    EXPECT_LT(glm::length(p.dv - dv), 1e-4 * std::max(1.0, glm::length(dv)));
    EXPECT_NEAR(glm::length(p.normal), 1.0, 1e-12);
    EXPECT_NEAR(glm::dot(p.normal, glm::normalize(p.du)), 0.0, 1e-12);
    EXPECT_NEAR(glm::dot(p.normal, glm::normalize(p.dv)), 0.0, 1e-12);
    EXPECT_GT(p.normal.z, 0.0);
    terrain::SurfaceSecond d2 = s.EvaluateSecond(uu, vv);
    glm::dvec3 duu = (s.Evaluate(uu + h, vv).du - s.Evaluate(uu - h, vv).du) / (2 * h);
    glm::dvec3 duv = (s.Evaluate(uu, vv + h).du - s.Evaluate(uu, vv - h).du) / (2 * h);
    EXPECT_LT(glm::length(d2.duu - duu), 1e-3 * std::max(1.0, glm::length(duu)));
    EXPECT_LT(glm::length(d2.duv - duv), 1e-3 * std::max(1.0, glm::length(duv)));
  }
}

TEST(BSpline, ReproducesAPlaneExactly) {
  // Affine invariance: control points on a plane give a surface on that plane,
  // including near the clamped edges where x(u) is not linear.
  auto plane = [](double x, double y) { return 1200.0 + 0.37 * x - 0.21 * y; };
  terrain::BSplineSurface s = test::SurfaceOf(9, 6, 50.0, plane);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, s.uMax()), v(0.0, s.vMax());
  for (int k = 0; k < 2000; ++k) {
    terrain::SurfacePoint p = s.Evaluate(u(rng), v(rng));
    EXPECT_NEAR(p.p.z, plane(p.p.x, p.p.y), 1e-9);
    glm::dvec3 n = glm::normalize(glm::dvec3(-0.37, 0.21, 1.0));
    EXPECT_NEAR(glm::length(p.normal - n), 0.0, 1e-12);
  }
}

TEST(BSpline, PassesThroughCornersAndEdgeRowsAlone) {
  terrain::ControlNet net = RandomNet(7, 6, 9);
  terrain::BSplineSurface s(net);
  auto cp = [&](int i, int j) { return glm::dvec3(net.xs[i], net.ys[j], net.z[j * net.nx() + i]); };
  EXPECT_LT(glm::length(s.Position(0, 0) - cp(0, 0)), 1e-9);
  EXPECT_LT(glm::length(s.Position(s.uMax(), 0) - cp(6, 0)), 1e-9);
  EXPECT_LT(glm::length(s.Position(0, s.vMax()) - cp(0, 5)), 1e-9);
  EXPECT_LT(glm::length(s.Position(s.uMax(), s.vMax()) - cp(6, 5)), 1e-9);
  // The edge v = 0 is the B-spline curve of the edge row alone: changing every
  // interior control point leaves it unchanged (Figure 3: only the edge samples bind it).
  terrain::ControlNet moved = net;
  for (int j = 1; j < net.ny(); ++j)
    for (int i = 0; i < net.nx(); ++i) moved.z[j * net.nx() + i] += 300.0 * (i + j);
  terrain::BSplineSurface s2(moved);
  std::vector<double> row0(net.z.begin(), net.z.begin() + net.nx());
  for (double u = 0; u <= s.uMax(); u += 0.125) {
    EXPECT_NEAR(s2.Position(u, 0).z, s.Position(u, 0).z, 1e-9);
    EXPECT_NEAR(s.Position(u, 0).z, DeBoor(row0, u), 1e-9);
  }
  // Where the edge row is straight, the edge passes through every edge sample.
  terrain::ControlNet straight = net;
  for (int i = 0; i < net.nx(); ++i) straight.z[i] = 1000.0 + 2.0 * net.xs[i] / 50.0;
  terrain::BSplineSurface s3(straight);
  for (double u = 0; u <= s3.uMax(); u += 0.25) {
    glm::dvec3 p = s3.Position(u, 0);
    EXPECT_NEAR(p.z, 1000.0 + 2.0 * p.x / 50.0, 1e-9);
  }
}

TEST(BSpline, IsC2AcrossKnots) {
  terrain::ControlNet net = RandomNet(10, 10, 21);
  terrain::BSplineSurface s(net);
  const double e = 1e-7;
  for (int k = 1; k < net.nx() - 3; ++k)
    for (double v : {0.3, 2.5, 5.9}) {
      terrain::SurfacePoint a = s.Evaluate(k - e, v), b = s.Evaluate(k + e, v);
      terrain::SurfaceSecond a2 = s.EvaluateSecond(k - e, v), b2 = s.EvaluateSecond(k + e, v);
      EXPECT_LT(glm::length(a.p - b.p), 1e-3);
      EXPECT_LT(glm::length(a.du - b.du), 1e-2);
      // The second derivative is continuous; the third jumps, so the gap is O(e).
      EXPECT_LT(glm::length(a2.duu - b2.duu), 1e-2) << "knot " << k;
      EXPECT_LT(glm::length(a2.duv - b2.duv), 1e-2) << "knot " << k;
    }
}

TEST(BSpline, GridEvaluationEqualsPointEvaluation) {
  terrain::ControlNet net = RandomNet(11, 9, 33);
  terrain::BSplineSurface s(net);
  std::vector<double> us = {0.0, 0.4, 1.0, 3.3, 7.9, 8.0}, vs = {0.0, 0.1, 2.5, 6.0};
  std::vector<terrain::SurfacePoint> out(us.size() * vs.size());
  s.EvaluateGrid(us, vs, out);
  for (size_t j = 0; j < vs.size(); ++j)
    for (size_t i = 0; i < us.size(); ++i) {
      terrain::SurfacePoint p = s.Evaluate(us[i], vs[j]);
      const terrain::SurfacePoint& g = out[j * us.size() + i];
      EXPECT_LT(glm::length(g.p - p.p), 1e-9);
      EXPECT_LT(glm::length(g.du - p.du), 1e-9);
      EXPECT_LT(glm::length(g.dv - p.dv), 1e-9);
      EXPECT_LT(glm::length(g.normal - p.normal), 1e-12);
    }
}

TEST(BSpline, UtmSizedCoordinatesHoldToAMillimetre) {
  // Control points relative to a local origin keep positions exact at 4.1e6 m northing.
  terrain::ControlGrid grid;
  grid.nx = 8;
  grid.ny = 8;
  grid.spacing = 50.0;
  grid.origin = {330000.0, 4116000.0};
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 8; ++i) grid.z.push_back(1500.0 + 0.1 * i - 0.2 * j);
  glm::dvec2 origin(330249.0, 4116123.0);
  terrain::BSplineSurface s(terrain::NetFromGrid(grid, origin, 1.5));
  for (double u = 0; u <= s.uMax(); u += 0.37)
    for (double v = 0; v <= s.vMax(); v += 0.41) {
      glm::dvec3 p = s.Position(u, v);
      long double east = static_cast<long double>(origin.x) + p.x;
      long double north = static_cast<long double>(origin.y) + p.y;
      long double i = (east - 330000.0L) / 50.0L, j = (north - 4116000.0L) / 50.0L;
      long double z = 1.5L * (1500.0L + 0.1L * i - 0.2L * j);
      EXPECT_LT(std::abs(static_cast<double>(z - p.z)), 1e-3);
      EXPECT_GE(static_cast<double>(east), 330000.0 - 1e-3);
    }
}

}  // namespace
}  // namespace penrelief
