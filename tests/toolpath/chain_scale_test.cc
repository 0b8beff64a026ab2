// Chaining and ink coverage at scale: thousands of coincident ends chain as
// the plain scan would (the same output), and the coverage raster equals a
// brute-force one pixel for pixel.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "tests/support/drawings.h"
#include "toolpath/toolpath.h"

namespace penrelief {
namespace {

// ChainLines' rule written plainly (quadratic): start at ends of odd degree,
// then the rest; continue with the free same-layer end within tol whose
// direction has the largest dot with the heading, the lowest end on ties.
toolpath::Drawing ReferenceChain(const toolpath::Drawing& d, double tol) {
  const size_t n = d.lines.size();
  std::vector<glm::dvec2> ends(2 * n), dir(2 * n);
  for (size_t i = 0; i < n; ++i) {
    const toolpath::Drawing::Line& l = d.lines[i];
    ends[2 * i] = d.pts[l.first];
    ends[2 * i + 1] = d.pts[l.first + l.count - 1];
    glm::dvec2 v0 = d.pts[l.first + 1] - d.pts[l.first];
    glm::dvec2 v1 = d.pts[l.first + l.count - 2] - d.pts[l.first + l.count - 1];
    dir[2 * i] = glm::length(v0) > 0 ? v0 / glm::length(v0) : v0;
    dir[2 * i + 1] = glm::length(v1) > 0 ? v1 / glm::length(v1) : v1;
  }
  // Clusters by transitive closure (the test inputs meet exactly, so this is exact equality).
  std::vector<uint32_t> degree(2 * n, 0);
  for (size_t e = 0; e < 2 * n; ++e)
    for (size_t f = 0; f < 2 * n; ++f)
      if (glm::distance(ends[e], ends[f]) <= tol) ++degree[e];
  std::vector<uint32_t> starts;
  for (uint32_t e = 0; e < 2 * n; ++e)
    if (degree[e] % 2 == 1) starts.push_back(e);
  for (uint32_t e = 0; e < 2 * n; ++e)
    if (degree[e] % 2 == 0) starts.push_back(e);
  std::vector<uint8_t> used(n, 0);
  toolpath::Drawing out;
  out.pageWidthMm = d.pageWidthMm;
  out.pageHeightMm = d.pageHeightMm;
  out.layers = d.layers;
  for (uint32_t s : starts) {
    if (used[s / 2]) continue;
    std::vector<uint32_t> chain;
    uint32_t e = s;
    while (e != UINT32_MAX) {
      used[e / 2] = 1;
      chain.push_back(e);
      const uint32_t exit = e % 2 == 1 ? e - 1 : e + 1;
      const glm::dvec2 heading = -dir[exit];
      uint32_t best = UINT32_MAX;
      double bestDot = -2;
      for (uint32_t f = 0; f < 2 * n; ++f) {
        if (used[f / 2] || d.lines[f / 2].layer != d.lines[s / 2].layer) continue;
        if (glm::distance(ends[f], ends[exit]) > tol) continue;
        const double dot = glm::dot(heading, dir[f]);
        if (dot > bestDot) bestDot = dot, best = f;
      }
      e = best;
    }
    toolpath::Drawing::Line l;
    l.first = static_cast<uint32_t>(out.pts.size());
    l.layer = d.lines[s / 2].layer;
    for (uint32_t c : chain) {
      const toolpath::Drawing::Line& src = d.lines[c / 2];
      for (uint32_t j = 0; j < src.count; ++j) {
        const uint32_t k = c % 2 == 1 ? src.first + src.count - 1 - j : src.first + j;
        if (out.pts.size() > l.first && out.pts.back() == d.pts[k]) continue;
        out.pts.push_back(d.pts[k]);
      }
    }
    l.count = static_cast<uint32_t>(out.pts.size()) - l.first;
    out.lines.push_back(l);
  }
  return out;
}

using test::PolylinesOf;

TEST(ChainScale, ThousandsOfCoincidentCopiesChainAsThePlainScan) {
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 200;
  for (int i = 0; i < 2000; ++i) d.Add(0, {{20, 20}, {100, 60}, {180, 180}}, 0.3f);
  toolpath::Drawing c = toolpath::ChainLines(d, 0.05, 0.0);
  EXPECT_EQ(PolylinesOf(c), PolylinesOf(ReferenceChain(d, 0.05)));
  ASSERT_EQ(c.lines.size(), 1u);  // back and forth, one chain
  EXPECT_EQ(c.lines[0].count, 2u * 2000 + 1);
}

TEST(ChainScale, StarRaysPairWithTheirOppositeAsThePlainScan) {
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 200;
  const int rays = 1024;
  for (int i = 0; i < rays; ++i) {
    const double a = 2 * std::numbers::pi * i / rays;
    d.Add(0, {{100, 100}, {100 + 90 * std::cos(a), 100 + 90 * std::sin(a)}}, 0.3f);
  }
  toolpath::Drawing c = toolpath::ChainLines(d, 0.05, 0.0);
  EXPECT_EQ(PolylinesOf(c), PolylinesOf(ReferenceChain(d, 0.05)));
  ASSERT_EQ(c.lines.size(), static_cast<size_t>(rays / 2));
  for (const auto& line : PolylinesOf(c))  // straight through the centre
    EXPECT_NEAR(glm::distance(line.front(), line.back()), 180, 1e-9);
}

TEST(ChainScale, RandomHubsWithLayersAndZeroLengthEndsChainAsThePlainScan) {
  std::mt19937 rng(14);
  std::uniform_int_distribution<int> hub(0, 3), layer(0, 1), coin(0, 9);
  std::uniform_real_distribution<double> u(-1, 1);
  const glm::dvec2 hubs[4] = {{10, 10}, {50, 10}, {10, 50}, {50, 50}};
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 100;
  d.layers = {"a", "b"};
  for (int i = 0; i < 600; ++i) {
    glm::dvec2 a = hubs[hub(rng)], b = hubs[hub(rng)];
    std::vector<glm::dvec2> pts{a};
    if (coin(rng) == 0) pts.push_back(a);  // a first segment of length 0
    pts.push_back(0.5 * (a + b) + glm::dvec2(u(rng), u(rng)) * 5.0);
    pts.push_back(b);
    d.Add(static_cast<uint16_t>(layer(rng)), pts, 0.3f);
  }
  EXPECT_EQ(PolylinesOf(toolpath::ChainLines(d, 0.05, 0.0)), PolylinesOf(ReferenceChain(d, 0.05)));
}

TEST(InkCoverageScale, EqualsABruteForceRasterPixelForPixel) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 60);
  std::vector<toolpath::PenPath> paths;
  for (int i = 0; i < 60; ++i) {
    toolpath::PenPath p;
    p.pts = {{u(rng), u(rng)}, {u(rng), u(rng)}, {u(rng), u(rng)}};
    if (i % 10 == 0) p.pts.push_back(p.pts.back());                  // a point segment
    if (i % 7 == 0) p.pts = {{5, 5 + i * 0.1}, {55, 5 + i * 0.1}};   // horizontal
    if (i % 11 == 0) p.pts = {{5 + i * 0.1, 5}, {5 + i * 0.1, 55}};  // vertical
    paths.push_back(p);
  }
  paths.push_back(paths[3]);  // a repeat
  const double pen = 0.5, pxPerMm = 10;
  toolpath::InkCoverage cov(paths, pen, 60, 60, pxPerMm);
  const double r = 0.5 * pen * pxPerMm;
  int inked = 0;
  for (int y = 0; y < 600; ++y)
    for (int x = 0; x < 600; ++x) {
      const glm::dvec2 c(x + 0.5, y + 0.5);
      bool want = false;
      for (const toolpath::PenPath& p : paths)
        for (size_t i = 0; i + 1 < p.pts.size() && !want; ++i) {
          const glm::dvec2 a = p.pts[i] * pxPerMm, ab = p.pts[i + 1] * pxPerMm - a;
          const double len2 = glm::dot(ab, ab);
          const double t = len2 > 0 ? std::clamp(glm::dot(c - a, ab) / len2, 0.0, 1.0) : 0.0;
          const glm::dvec2 q = a + t * ab - c;
          want = glm::dot(q, q) <= r * r;
        }
      ASSERT_EQ(cov.Inked((x + 0.5) / pxPerMm, (y + 0.5) / pxPerMm), want) << x << ", " << y;
      inked += want;
    }
  EXPECT_GT(inked, 10000);
}

// Issue 14's cases, by counted work (never wall time): the quadratic code
// compared every end in a cluster with every other and scanned the whole
// cluster at each chain step, 2 n^2 for n coincident lines.
TEST(ChainScale, SixteenThousandCoincidentCopiesCostAFewComparisonsEach) {
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 200;
  const int64_t n = 16384;
  for (int64_t i = 0; i < n; ++i) d.Add(0, {{20, 20}, {100, 60}, {180, 180}}, 0.3f);
  toolpath::ChainWork work;
  toolpath::Drawing c = toolpath::ChainLines(d, 0.05, 0.0, nullptr, &work);
  ASSERT_EQ(c.lines.size(), 1u);
  EXPECT_EQ(c.lines[0].count, 2u * n + 1);
  EXPECT_LT(work.endComparisons + work.candidates, 16 * n)
      << work.endComparisons << " " << work.candidates;
}

TEST(ChainScale, EightThousandRayStarCostsAFewComparisonsPerRay) {
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 200;
  const int64_t rays = 8192;
  for (int64_t i = 0; i < rays; ++i) {
    const double a = 2 * std::numbers::pi * static_cast<double>(i) / rays;
    d.Add(0, {{100, 100}, {100 + 90 * std::cos(a), 100 + 90 * std::sin(a)}}, 0.3f);
  }
  toolpath::ChainWork work;
  toolpath::Drawing c = toolpath::ChainLines(d, 0.05, 0.0, nullptr, &work);
  EXPECT_EQ(c.lines.size(), static_cast<size_t>(rays / 2));
  EXPECT_LT(work.endComparisons + work.candidates, 16 * rays)
      << work.endComparisons << " " << work.candidates;
}

TEST(InkCoverageScale, TwoHundredFiftyDiagonalsTestPixelsByLengthNotBox) {
  // 250 diagonals across a 200 mm square at 10 px/mm: their bounding boxes
  // hold 6e8 pixels, the bands within the pen's reach of them a hundred times fewer.
  std::vector<toolpath::PenPath> paths;
  double bandPx = 0, boxPx = 0;
  const double pen = 0.5, pxPerMm = 10, r = 0.5 * pen * pxPerMm;
  for (int i = 0; i < 250; ++i) {
    toolpath::PenPath p;
    const double o = 0.4 * i;
    p.pts = {{o, 0}, {200, 200 - o}};
    const glm::dvec2 ab = (p.pts[1] - p.pts[0]) * pxPerMm;
    bandPx += (glm::length(ab) + 2 * r + 2) * (2 * r + 3);
    boxPx += (std::abs(ab.x) + 2 * r) * (std::abs(ab.y) + 2 * r);
    paths.push_back(p);
  }
  toolpath::InkCoverage cov(paths, pen, 200, 200, pxPerMm);
  EXPECT_TRUE(cov.Inked(100, 100));
  EXPECT_GT(cov.PixelTests(), 250 * 2000);  // every diagonal's band was tested
  EXPECT_LT(static_cast<double>(cov.PixelTests()), 2 * bandPx);
  EXPECT_LT(2 * bandPx, boxPx / 25);  // and the bound tells the two apart
}

TEST(SimplifyScale, RepeatedDrawingKeepsItsShape) {
  // A curve drawn back and forth 3000 times: exact ties everywhere.
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 100;
  std::vector<glm::dvec2> pts;
  for (int rep = 0; rep < 3000; ++rep)
    for (int k = 0; k <= 20; ++k) {
      const int j = rep % 2 == 0 ? k : 20 - k;
      if (rep > 0 && k == 0) continue;
      pts.push_back({j * 4.0, 50 + 30 * std::sin(j * 0.3)});
    }
  d.Add(0, pts, 0.3f);
  double dev = 0;
  toolpath::Drawing s = toolpath::SimplifyLines(d, 0.05, &dev);
  EXPECT_LE(dev, 0.05);
  EXPECT_EQ(s.pts.front(), pts.front());
  EXPECT_EQ(s.pts.back(), pts.back());
}

}  // namespace
}  // namespace penrelief
