// Rivers on the 1:25,000 Zion map (scenes/zion_map_pens.toml): the water
// layer follows the valleys of the raw DEM, not only of the smoothed surface
// it is traced on. Checked against D8 flow on the SRTM raster itself, in its
// own cells, depressions filled by an epsilon Priority-Flood (Barnes et al.
// 2014, the variant that drains flats): 90% of the rivers' length lies
// within one control-grid spacing (50 m) of a D8 path draining at least
// 10 ha. And along every river the width grows downstream from a tapered source.
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <queue>
#include <vector>

#include <gtest/gtest.h>

#include "render/scene/pipeline.h"
#include "render/scene/scene.h"

namespace penrelief {
namespace {

struct Segment {
  glm::dvec2 a, b;
};

// D8 paths of the raw DEM draining at least `minAreaM2`, in UTM 12N metres.
std::vector<Segment> RawD8Paths(const std::string& path, double minAreaM2) {
  GDALAllRegister();
  std::unique_ptr<GDALDataset> ds(static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly)));
  EXPECT_TRUE(ds);
  if (!ds) return {};
  const int nx = ds->GetRasterXSize(), ny = ds->GetRasterYSize();
  double gt[6];
  ds->GetGeoTransform(gt);
  std::vector<float> z(static_cast<size_t>(nx) * ny);
  EXPECT_EQ(
      ds->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, nx, ny, z.data(), nx, ny, GDT_Float32, 0, 0),
      CE_None);
  // Cell centres in UTM 12N (the map's CRS).
  OGRSpatialReference src, dst;
  src.importFromEPSG(4326);
  dst.importFromEPSG(32612);
  src.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  dst.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&src, &dst));
  const size_t n = z.size();
  std::vector<double> x(n), y(n);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const size_t q = static_cast<size_t>(j) * nx + i;
      x[q] = gt[0] + (i + 0.5) * gt[1];
      y[q] = gt[3] + (j + 0.5) * gt[5];
    }
  ct->Transform(static_cast<int>(n), x.data(), y.data());
  // Epsilon Priority-Flood from the raster's edge: every cell drains to a
  // strictly lower neighbour or off the edge.
  std::vector<double> filled(n);
  std::vector<uint8_t> seen(n, 0);
  std::vector<uint32_t> order;
  using Item = std::pair<double, uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      if (i == 0 || j == 0 || i == nx - 1 || j == ny - 1) {
        const size_t q = static_cast<size_t>(j) * nx + i;
        filled[q] = z[q];
        seen[q] = 1;
        open.push({filled[q], static_cast<uint32_t>(q)});
      }
  while (!open.empty()) {
    const auto [h, q] = open.top();
    open.pop();
    order.push_back(q);
    const int i = static_cast<int>(q % nx), j = static_cast<int>(q / nx);
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int a = i + di, b = j + dj;
        if ((di == 0 && dj == 0) || a < 0 || b < 0 || a >= nx || b >= ny) continue;
        const size_t r = static_cast<size_t>(b) * nx + a;
        if (seen[r]) continue;
        seen[r] = 1;
        filled[r] = std::max<double>(z[r], std::nextafter(h, 1e300));
        open.push({filled[r], static_cast<uint32_t>(r)});
      }
  }
  // D8: the steepest drop in metres per metre; area from the cells' ground size.
  std::vector<int64_t> to(n, -1);
  std::vector<double> area(n);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const size_t q = static_cast<size_t>(j) * nx + i;
      const size_t east = static_cast<size_t>(j) * nx + std::min(i + 1, nx - 1);
      const size_t south = static_cast<size_t>(std::min(j + 1, ny - 1)) * nx + i;
      area[q] = std::max(1.0, std::hypot(x[east] - x[q], y[east] - y[q])) *
                std::max(1.0, std::hypot(x[south] - x[q], y[south] - y[q]));
      if (i == 0 || j == 0 || i == nx - 1 || j == ny - 1) continue;
      double best = 0;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const size_t r = static_cast<size_t>(j + dj) * nx + (i + di);
          if (r == q || !(filled[r] < filled[q])) continue;
          const double drop = (filled[q] - filled[r]) / std::hypot(x[r] - x[q], y[r] - y[q]);
          if (drop > best) best = drop, to[q] = static_cast<int64_t>(r);
        }
    }
  for (auto it = order.rbegin(); it != order.rend(); ++it)
    if (to[*it] >= 0) area[static_cast<size_t>(to[*it])] += area[*it];
  std::vector<Segment> out;
  for (size_t q = 0; q < n; ++q)
    if (to[q] >= 0 && area[q] >= minAreaM2) {
      const size_t r = static_cast<size_t>(to[q]);
      out.push_back({{x[q], y[q]}, {x[r], y[r]}});
    }
  return out;
}

double SegmentDistance(glm::dvec2 p, const Segment& s) {
  const glm::dvec2 ab = s.b - s.a;
  const double l2 = glm::dot(ab, ab);
  const double t = l2 > 0 ? std::clamp(glm::dot(p - s.a, ab) / l2, 0.0, 1.0) : 0.0;
  return glm::distance(p, s.a + t * ab);
}

TEST(Rivers, TheWaterLayerFollowsTheRawDemsD8PathsAndWidensDownstream) {
  const scene::Scene sc = scene::LoadScene(PENRELIEF_SOURCE_DIR "/scenes/zion_map_pens.toml");
  ASSERT_TRUE(sc.hachures.rivers.enabled);
  const scene::DrawingJob job = scene::BuildDrawingJob(sc);
  const std::optional<terrain::PageFromCrs> affine = job.mesh.camera.PageFromCrsAffine();
  ASSERT_TRUE(affine);
  // Page mm back to CRS metres.
  const double det = affine->a * affine->e - affine->b * affine->d;
  auto crsOf = [&](glm::dvec2 p) {
    const double u = p.x - affine->c, v = p.y - affine->f;
    return glm::dvec2((affine->e * u - affine->b * v) / det,
                      (-affine->d * u + affine->a * v) / det);
  };
  const std::vector<Segment> d8 = RawD8Paths(sc.dem.path, 1e5);
  ASSERT_GT(d8.size(), 1000u);
  // The D8 segments bucketed on a 100 m grid.
  const double cell = 100.0, reach = sc.grid.spacingM;
  glm::dvec2 lo(1e300), hi(-1e300);
  for (const Segment& s : d8)
    lo = glm::min(lo, glm::min(s.a, s.b)), hi = glm::max(hi, glm::max(s.a, s.b));
  const int gx = static_cast<int>((hi.x - lo.x) / cell) + 1,
            gy = static_cast<int>((hi.y - lo.y) / cell) + 1;
  std::vector<std::vector<uint32_t>> grid(static_cast<size_t>(gx) * gy);
  for (uint32_t k = 0; k < d8.size(); ++k) {
    const glm::dvec2 m = 0.5 * (d8[k].a + d8[k].b);
    grid[static_cast<size_t>((m.y - lo.y) / cell) * gx + static_cast<size_t>((m.x - lo.x) / cell)]
        .push_back(k);
  }
  auto nearD8 = [&](glm::dvec2 p) {
    const int cx = static_cast<int>((p.x - lo.x) / cell),
              cy = static_cast<int>((p.y - lo.y) / cell);
    for (int y = cy - 2; y <= cy + 2; ++y)
      for (int x = cx - 2; x <= cx + 2; ++x) {
        if (x < 0 || y < 0 || x >= gx || y >= gy) continue;
        for (uint32_t k : grid[static_cast<size_t>(y) * gx + x])
          if (SegmentDistance(p, d8[k]) <= reach) return true;
      }
    return false;
  };

  const lines::StrokeSet& v = job.drawing.visible;
  double total = 0, near = 0;
  int rivers = 0, widening = 0, tapered = 0;
  for (const lines::StrokeSet::Stroke& s : v.strokes) {
    if (s.cls != lines::StrokeClass::Water || s.count < 2) continue;
    ++rivers;
    for (uint32_t k = s.first; k + 1 < s.first + s.count; ++k) {
      const glm::dvec2 a = crsOf(v.page[k]), b = crsOf(v.page[k + 1]);
      const double len = glm::distance(a, b);
      const int steps = std::max(1, static_cast<int>(std::ceil(len / 5.0)));
      for (int t = 0; t < steps; ++t) {
        const glm::dvec2 p = glm::mix(a, b, (t + 0.5) / steps);
        total += len / steps;
        if (nearD8(p)) near += len / steps;
      }
    }
    bool grows = true;
    for (uint32_t k = s.first; k + 1 < s.first + s.count; ++k)
      grows = grows && v.widthPt[k + 1] >= v.widthPt[k] - 1e-6f;
    widening += grows;
    tapered += v.widthPt[s.first] < 0.5f * v.widthPt[s.first + s.count - 1];
  }
  const double share = total > 0 ? near / total : 0;
  std::printf(
      "zion_map rivers: %d lines, %.1f km of river; %.1f%% within %.0f m of a D8 path of the raw "
      "DEM draining 10 ha or more (%zu such D8 steps); %d of %d widen downstream, %d tapered at "
      "the source\n",
      rivers, total / 1000, 100 * share, reach, d8.size(), widening, rivers, tapered);
  EXPECT_GE(rivers, 20);
  EXPECT_GE(share, 0.90);
  EXPECT_EQ(widening, rivers);
  EXPECT_EQ(tapered, rivers);
}

}  // namespace
}  // namespace penrelief
