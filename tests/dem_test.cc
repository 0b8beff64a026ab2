// DEM ingest through real GDAL on the bundled real DEM files and damaged ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/error.h"
#include "render/terrain/dem.h"
#include "tests/support/errors.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

// The kind and message of the Error that `f` throws.
std::pair<ErrorKind, std::string> ErrorOf(const std::function<void()>& f) {
  const test::Refusal r = test::RefusalOf(f);
  return {r.kind, r.message};
}

TEST(Dem, GeoTiffInDegreesIsReprojectedToItsUtmZone) {
  terrain::Dem dem = terrain::Dem::Open(test::BundledDem("data/zion_srtm.tif"));
  const terrain::DemInfo& i = dem.info();
  EXPECT_EQ(i.driver, "GTiff");
  EXPECT_TRUE(i.reprojected);
  EXPECT_EQ(i.epsg, 32612);  // UTM 12N, the zone of the raster's centre (113.05 W)
  EXPECT_DOUBLE_EQ(i.zMinM, 1024.0);
  EXPECT_DOUBLE_EQ(i.zMaxM, 2892.0);
  // The paper's viewpoint is inside; gdallocationinfo gives 1439 m for its cell
  // (SOURCES.md's 1313 m is for the rounded 37.177 N, 112.913 W, on a steep slope).
  glm::dvec2 eye(330249, 4116000);
  EXPECT_TRUE(i.footprintBox.Contains(eye));
  EXPECT_NEAR(*dem.ElevationAt(eye), 1439.0, 15.0);
  // The West Temple summit cell: 2379 m at 37.21 N, 113.02 W (320754 E, 4120080 N).
  EXPECT_NEAR(*dem.ElevationAt({320754, 4120080}), 2379.0, 40.0);
}

TEST(Dem, EpsgFromTheSceneOverridesTheUtmChoice) {
  terrain::DemSource s = test::BundledDem("data/zion_srtm.tif");
  s.epsg = 32611;
  terrain::Dem dem = terrain::Dem::Open(s);
  EXPECT_EQ(dem.info().epsg, 32611);
  s.epsg = 4326;  // geographic: not metric
  EXPECT_EQ(ErrorOf([&] { terrain::Dem::Open(s); }).first, ErrorKind::Usage);
}

TEST(Dem, UsgsNativeDemKeepsItsMetricUtm) {
  terrain::Dem dem = terrain::Dem::Open(test::BundledDem("data/SainteHelens.dem"));
  const terrain::DemInfo& i = dem.info();
  EXPECT_EQ(i.driver, "USGSDEM");
  EXPECT_FALSE(i.reprojected);
  EXPECT_NEAR(i.footprintBox.min.x, 557790.0, 20.0);
  EXPECT_DOUBLE_EQ(i.zMinM, 682.0);
  EXPECT_DOUBLE_EQ(i.zMaxM, 2543.0);
  EXPECT_NEAR(i.resolutionM, 30.0, 1e-9);
  // The corners are voids (nodata -32767) outside the quadrangle's profiles.
  EXPECT_FALSE(dem.ElevationAt({557820, 5122000}).has_value());
}

TEST(Dem, UsgsDemInFeetIsConvertedToMetres) {
  terrain::Dem dem = terrain::Dem::Open(test::BundledDem("data/sanfranciscos.dem"));
  EXPECT_EQ(dem.info().verticalUnit, "ft");
  EXPECT_DOUBLE_EQ(dem.info().metresPerUnit, 0.3048);
  EXPECT_NEAR(dem.info().zMaxM, 1314.0 * 0.3048, 1e-9);
  terrain::ControlGrid g = dem.Resample({549000, 4170000}, 5, 5, 30.0);
  for (double z : g.z) EXPECT_LT(z, 1314.0 * 0.3048 + 1e-6);
}

TEST(Dem, SrtmHgtOpensAndGoesToUtm32) {
  terrain::Dem dem = terrain::Dem::Open(test::BundledDem("data/N57E011.hgt"));
  EXPECT_EQ(dem.info().driver, "SRTMHGT");
  EXPECT_EQ(dem.info().epsg, 32632);
  EXPECT_DOUBLE_EQ(dem.info().zMinM, -6.0);
  EXPECT_DOUBLE_EQ(dem.info().zMaxM, 163.0);
}

TEST(Dem, EsriAsciiGridWithoutCrsNeedsACellSize) {
  auto [kind, msg] = ErrorOf([] { terrain::Dem::Open(test::BundledDem("data/exampleDEM.txt")); });
  EXPECT_EQ(kind, ErrorKind::Data);
  EXPECT_NE(msg.find("exampleDEM.txt"), std::string::npos);
  EXPECT_NE(msg.find("dem.cell_size_m"), std::string::npos);
  terrain::DemSource s = test::BundledDem("data/exampleDEM.txt");
  s.cellSizeM = 91.6667;
  terrain::Dem dem = terrain::Dem::Open(s);
  EXPECT_EQ(dem.info().driver, "AAIGrid");
  EXPECT_FALSE(dem.info().reprojected);
  EXPECT_NEAR(dem.info().footprintBox.min.x, 319370.829, 1e-3);  // the file's xllcorner
  EXPECT_NEAR(dem.info().zMaxM, 2059.5, 0.1);
  // A cell size is refused for a raster that has a CRS.
  terrain::DemSource bad = test::BundledDem("data/zion_srtm.tif");
  bad.cellSizeM = 30;
  EXPECT_EQ(ErrorOf([&] { terrain::Dem::Open(bad); }).first, ErrorKind::Usage);
}

TEST(Dem, DamagedAndMissingFilesAreDataErrors) {
  for (const char* rel : {"data/derived/SainteHelens_truncated.dem", "data/no_such.tif",
                          "scenes/zion.toml", "data"}) {
    auto [kind, msg] = ErrorOf([&] { terrain::Dem::Open(test::BundledDem(rel)); });
    EXPECT_EQ(kind, ErrorKind::Data) << rel;
    EXPECT_NE(msg.find(rel), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
  EXPECT_NE(ErrorOf([] {
              terrain::Dem::Open(test::BundledDem("data/derived/SainteHelens_truncated.dem"));
            }).second.find("truncated or damaged"),
            std::string::npos);
}

TEST(Dem, CrlfVariantIsReadOrRefusedCleanly) {
  // GDAL 3.6 cannot read the CRLF record variant; newer GDAL may. Either way: no crash,
  // and if it reads, it matches the original.
  try {
    terrain::Dem dem = terrain::Dem::Open(test::BundledDem("data/derived/SainteHelens_crlf.dem"));
    EXPECT_DOUBLE_EQ(dem.info().zMaxM, 2543.0);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Data);
  }
}

TEST(Dem, AllVoidRasterIsRefused) {
  test::ScratchDir dir;
  std::string p = dir.File("void.tif");
  test::WriteGeoTiff(p, 10, 10, 500000, 4000000, 30, 32612, std::vector<float>(100, -9999.0f),
                     -9999.0);
  auto [kind, msg] = ErrorOf([&] { terrain::Dem::Open(test::DemAt(p)); });
  EXPECT_EQ(kind, ErrorKind::Data);
  EXPECT_NE(msg.find("void"), std::string::npos) << msg;
}

TEST(Dem, ResampleOfAPlaneLandsOnTheNodes) {
  // Area-averaging and bilinear both reproduce a plane at the node positions,
  // which catches any half-pixel shift in the grid placement.
  test::ScratchDir dir;
  std::string p = dir.File("plane.tif");
  auto plane = [](double x, double y) {
    return 100.0 + 0.01 * (x - 500000) + 0.02 * (y - 4000000);
  };
  test::WriteGeoTiffOf(p, 200, 200, 500000, 4006000, 30, 32612, plane);
  terrain::Dem dem = terrain::Dem::Open(test::DemAt(p));
  for (double spacing : {50.0, 90.0, 10.0}) {
    terrain::ControlGrid g = dem.Resample({501000, 4001000}, 6, 7, spacing);
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        glm::dvec2 xy = g.NodeXY(i, j);
        // GDAL's area weights are approximate (a few percent of a pixel); a
        // half-pixel shift would be 15 m here, 0.34 m of elevation.
        double tol = spacing > 30 ? 0.05 : 1e-3;
        EXPECT_NEAR(g.at(i, j), plane(xy.x, xy.y), tol) << "spacing " << spacing;
      }
  }
}

TEST(Dem, ReprojectedResampleMatchesTheExactTransform) {
  // Resample approximates the reprojection to a thousandth of a cell;
  // ElevationAt reprojects each point exactly and interpolates bilinearly as
  // GDAL does (the two agree to 1e-9 m with the exact transform in both). On
  // Zion's cliffs, under 100 m between neighbouring cells, a thousandth of a
  // cell moves a height by under 0.1 m.
  terrain::Dem dem = terrain::Dem::Open(test::BundledDem("data/zion_srtm.tif"));
  ASSERT_TRUE(dem.info().reprojected);
  ASSERT_GT(dem.info().resolutionM, 20.0);  // 20 m nodes: bilinear, not averaging
  terrain::ControlGrid g = dem.Resample({318000, 4112000}, 40, 36, 20.0);
  int compared = 0;
  double worst = 0.0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      std::optional<double> z = dem.ElevationAt(g.NodeXY(i, j));
      if (!z) continue;
      worst = std::max(worst, std::abs(g.at(i, j) - *z));
      ++compared;
    }
  EXPECT_GT(compared, 1400);
  EXPECT_LT(worst, 0.1);
}

TEST(Dem, VerticalUnitsFromTheBandAreHonoured) {
  test::ScratchDir dir;
  std::string p = dir.File("feet.tif");
  test::WriteGeoTiff(p, 4, 4, 500000, 4000000, 30, 32612, std::vector<float>(16, 1000.0f), {},
                     "ft");
  EXPECT_NEAR(terrain::Dem::Open(test::DemAt(p)).info().zMaxM, 304.8, 1e-9);
  std::string q = dir.File("furlong.tif");
  test::WriteGeoTiff(q, 4, 4, 500000, 4000000, 30, 32612, std::vector<float>(16, 1.0f), {},
                     "furlong");
  EXPECT_EQ(ErrorOf([&] { terrain::Dem::Open(test::DemAt(q)); }).first, ErrorKind::Data);
}

TEST(Dem, UtmZoneHandlesTheExceptions) {
  EXPECT_EQ(terrain::UtmZone(-113.05, 37.3), 12);
  EXPECT_EQ(terrain::UtmZone(5.0, 60.0), 32);   // south-west Norway
  EXPECT_EQ(terrain::UtmZone(15.0, 78.0), 33);  // Svalbard
  EXPECT_EQ(terrain::UtmZone(180.0, 0.0), 60);
}

}  // namespace
}  // namespace penrelief
