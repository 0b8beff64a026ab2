// DEMs as users have them (issue 13), on real files under data/ and
// data/derived/ (see data/SOURCES.md for how each derived file was made).
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <numbers>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "core/error.h"
#include "machine/profile.h"
#include "render/lines/stroke_io.h"
#include "render/scene/pipeline.h"
#include "render/scene/starter_scene.h"
#include "render/scene/view_placement.h"
#include "render/terrain/dem.h"
#include "tests/support/errors.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

using test::SourcePath;

std::string ErrorOf(const std::function<void()>& f, ErrorKind* kind = nullptr) {
  const test::Refusal r = test::RefusalOf(f);
  if (kind) *kind = r.kind;
  return r.message;
}

bool AnyContains(const std::vector<std::string>& v, const std::string& what) {
  for (const std::string& s : v)
    if (s.find(what) != std::string::npos) return true;
  return false;
}

TEST(DemIngest, FeetStatedOnlyInMetadataAreFeet) {
  terrain::Dem dem =
      terrain::Dem::Open(test::BundledDem("data/derived/sanfrancisco_ftus_units_metadata.tif"));
  const terrain::DemInfo& i = dem.info();
  EXPECT_EQ(i.verticalUnit, "Feet");
  EXPECT_EQ(i.verticalUnitSource, "metadata UNITS");
  EXPECT_DOUBLE_EQ(i.metresPerUnit, 0.3048);
  EXPECT_NEAR(i.zMaxM, 1271 * 0.3048, 1e-9);  // gdalinfo -stats: 0 to 1271
  // dem.vertical_unit says it by hand, over the metadata.
  terrain::DemSource s = test::BundledDem("data/derived/sanfrancisco_ftus_units_metadata.tif");
  s.verticalUnit = "m";
  terrain::Dem metres = terrain::Dem::Open(s);
  EXPECT_EQ(metres.info().verticalUnitSource, "dem.vertical_unit");
  EXPECT_NEAR(metres.info().zMaxM, 1271.0, 1e-9);
}

TEST(DemIngest, FeetCrsWithoutAVerticalUnitIsAssumedWithAWarning) {
  test::ScratchDir dir;
  std::string p = dir.File("ftus.tif");
  // NAD83 / California zone 3 (ftUS), 10 ft cells, nothing said about z.
  test::WriteGeoTiffOf(p, 20, 20, 6000000, 2100000, 10, 2227, [](double, double) { return 100.0; });
  terrain::Dem dem = terrain::Dem::Open(test::DemAt(p));
  EXPECT_EQ(dem.info().verticalUnitSource, "horizontal CRS (assumed)");
  EXPECT_NEAR(dem.info().metresPerUnit, 1200.0 / 3937.0, 1e-12);
  ASSERT_TRUE(AnyContains(dem.info().warnings, "dem.vertical_unit")) << dem.info().warnings.size();
  EXPECT_TRUE(AnyContains(dem.info().warnings, "US survey foot"));
}

TEST(DemIngest, TruncatedRawBilIsAnErrorNamingBothSizes) {
  ErrorKind kind{};
  std::string msg = ErrorOf(
      [] { terrain::Dem::Open(test::BundledDem("data/derived/mongon_truncated.bil")); }, &kind);
  EXPECT_EQ(kind, ErrorKind::Data);
  EXPECT_NE(msg.find("mongon_truncated.bil"), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  EXPECT_NE(msg.find("54756"), std::string::npos) << msg;  // 117 x 117 x 4 bytes
  EXPECT_NE(msg.find("27378"), std::string::npos) << msg;  // half of them
}

TEST(DemIngest, ZeroBorderStripWarnsAndNodataSilencesIt) {
  terrain::Dem dem = terrain::Dem::Open(test::BundledDem("data/derived/mongon_zero_border.tif"));
  const std::vector<std::string>& w = dem.info().warnings;
  EXPECT_TRUE(AnyContains(w, "west border")) << (w.empty() ? "" : w[0]);
  EXPECT_TRUE(AnyContains(w, "south border"));
  EXPECT_TRUE(AnyContains(w, "8 columns wide"));
  EXPECT_TRUE(AnyContains(w, "dem.nodata = 0"));
  EXPECT_FALSE(AnyContains(w, "east border"));
  terrain::DemSource s = test::BundledDem("data/derived/mongon_zero_border.tif");
  s.noData = 0;
  terrain::Dem declared = terrain::Dem::Open(s);
  EXPECT_FALSE(AnyContains(declared.info().warnings, "border"));
  EXPECT_DOUBLE_EQ(declared.info().zMinM, 238.0);  // the original's minimum
  // The originals do not warn.
  EXPECT_FALSE(AnyContains(
      terrain::Dem::Open(test::BundledDem("data/mongon_aster_dem.tif")).info().warnings, "border"));
}

TEST(DemIngest, CrsLessLonLatGridPlacedWithDemCrs) {
  std::string msg =
      ErrorOf([] { terrain::Dem::Open(test::BundledDem("data/derived/lux_lonlat_nocrs.asc")); });
  EXPECT_NE(msg.find("dem.crs"), std::string::npos) << msg;
  terrain::DemSource s = test::BundledDem("data/derived/lux_lonlat_nocrs.asc");
  s.crs = "EPSG:4326";
  terrain::Dem grid = terrain::Dem::Open(s);
  terrain::Dem tif = terrain::Dem::Open(test::BundledDem("data/lux_elev.tif"));
  EXPECT_EQ(grid.info().epsg, 32632);
  EXPECT_TRUE(grid.info().reprojected);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(grid.info().footprintBox.min[k], tif.info().footprintBox.min[k], 1.0);
    EXPECT_NEAR(grid.info().footprintBox.max[k], tif.info().footprintBox.max[k], 1.0);
  }
  EXPECT_NEAR(grid.info().resolutionM, tif.info().resolutionM, 1e-6);
  s.crs = "EPSG:999999";
  ErrorKind kind{};
  msg = ErrorOf([&] { terrain::Dem::Open(s); }, &kind);
  EXPECT_EQ(kind, ErrorKind::Usage);
  EXPECT_NE(msg.find("dem.crs"), std::string::npos) << msg;
}

TEST(DemIngest, SpikeIsNamedAndDroppedOnRequest) {
  test::ScratchDir dir;
  std::string p = dir.File("spike.tif");
  std::vector<float> v(60 * 50);
  for (int r = 0; r < 50; ++r)
    for (int c = 0; c < 60; ++c) v[r * 60 + c] = static_cast<float>(300 + 2 * c + 3 * r);
  v[12 * 60 + 40] = 1e6f;
  test::WriteGeoTiff(p, 60, 50, 500000, 4001000, 20, 32612, v);
  terrain::Dem dem = terrain::Dem::Open(test::DemAt(p));
  EXPECT_EQ(dem.info().spikeCells, 1u);
  EXPECT_TRUE(AnyContains(dem.info().warnings, "column 40, row 12"));
  EXPECT_TRUE(AnyContains(dem.info().warnings, "dem.drop_spikes"));
  EXPECT_DOUBLE_EQ(dem.info().zMaxM, 1e6);
  terrain::DemSource s;
  s.path = p;
  s.dropSpikes = true;
  terrain::Dem dropped = terrain::Dem::Open(s);
  EXPECT_TRUE(dropped.info().spikesDropped);
  EXPECT_DOUBLE_EQ(dropped.info().zMaxM, 300 + 2 * 59 + 3 * 49);
  // The cell is a void now; its neighbours keep their values.
  glm::dvec2 cell(500000 + 40.5 * 20, 4001000 - 12.5 * 20);
  EXPECT_FALSE(dropped.ElevationAt(cell).has_value());
  EXPECT_TRUE(dropped.ElevationAt(cell + glm::dvec2(100, 0)).has_value());
}

TEST(DemIngest, NodataBorderIsNotDrawnAsTerrain) {
  // Luxembourg: nodata outside the national border. No stroke may lie over it.
  scene::Scene s =
      test::SceneOver(SourcePath("data/lux_elev.tif"), 500,
                      test::LookFrom({293500, 5460000, 12000}, 0, -25, 60, {480, 300}));
  s.view.verticalExaggeration = 3;
  scene::DrawingJob job = scene::BuildDrawingJob(s);
  EXPECT_GT(job.mesh.terrain.outsideNodes, 1000u);
  EXPECT_TRUE(AnyContains(job.warnings, "the surface ends there"));
  ASSERT_GT(job.drawing.visible.strokes.size(), 10u);
  terrain::Dem dem = terrain::Dem::Open(s.dem);
  size_t points = 0, overVoid = 0;
  const lines::StrokeSet& set = job.drawing.visible;
  for (const lines::StrokeSet::Stroke& st : set.strokes)
    for (uint32_t k = st.first; k < st.first + st.count; ++k) {
      glm::dvec2 crs = glm::dvec2(set.world[k]) + job.mesh.mesh.originXY;
      bool nearData = false;
      // Within about two source cells (600 m x 930 m) of a full 2 x 2 window of
      // data; three for silhouettes, which include the outline along the last
      // data cells, where a thin spit of data may have no full window at all.
      const double reach = st.cls == lines::StrokeClass::Silhouette ? 2250.0 : 1500.0;
      for (double dx = -reach; dx <= reach; dx += 750.0)
        for (double dy = -reach; dy <= reach; dy += 750.0)
          nearData = nearData || dem.ElevationAt(crs + glm::dvec2(dx, dy)).has_value();
      ++points;
      overVoid += !nearData;
    }
  EXPECT_GT(points, 100u);
  EXPECT_EQ(overVoid, 0u) << "of " << points << " stroke points";
  std::printf("lux: %zu stroke points, %zu over the void\n", points, overVoid);
}

TEST(DemIngest, WarpedCornersOfAReprojectedRasterAreNotNodataToDeclare) {
  // Zion is SRTM in WGS 84 drawn in UTM 12N: the control grid's corners lie
  // beyond the warped raster's outline. The surface ends there, but the file's
  // nodata is not wrong, so no warning suggests dem.nodata.
  scene::Scene s = scene::StarterScene(SourcePath("data/zion_srtm.tif"), std::nullopt);
  terrain::Dem dem = terrain::Dem::Open(s.dem);
  ASSERT_TRUE(dem.info().reprojected);
  terrain::ViewParams view = scene::ResolveView(s.view, s.placement, dem);
  terrain::Camera camera(view, terrain::LocalOriginFor(view));
  terrain::TerrainModel model = terrain::BuildTerrain(dem, camera, s.grid);
  EXPECT_GT(model.outsideNodes, 1000u);
  for (const std::string& w : model.warnings)
    EXPECT_EQ(w.find("dem.nodata"), std::string::npos) << w;
  for (const std::string& w : dem.info().warnings)
    EXPECT_EQ(w.find("dem.nodata"), std::string::npos) << w;
}

TEST(DemIngest, TheEdgeOfTheDataIsOutlinedButACropIsNot) {
  // A tilted plane seen straight down has no silhouettes: every silhouette-
  // class stroke is the outline, and it runs round the raster's edge, with
  // the paper's method and with hachures (whose silhouettes are not facets').
  test::ScratchDir dir;
  std::string p = dir.File("plane.tif");
  // Cell centres on the 20 m lattice, so every control node has data.
  test::WriteGeoTiffOf(p, 60, 60, 499990, 4001210, 20, 32612,
                       [](double x, double) { return 300 + 0.05 * (x - 500000); });
  scene::Scene s =
      test::SceneOver(p, 20, test::LookFrom({500600, 4000600, 3000}, 0, -90, 40, {320, 320}));
  for (lines::DrawMethod method : {lines::DrawMethod::Drainage, lines::DrawMethod::Hachures}) {
    SCOPED_TRACE(method == lines::DrawMethod::Drainage ? "drainage" : "hachures");
    s.hachures.method = method;
    scene::DrawingJob job = scene::BuildDrawingJob(s);
    const lines::StrokeSet& c = job.drawing.candidates;
    terrain::Box2 grid;  // the surface's extent on the ground
    for (const glm::dvec3& q : job.mesh.mesh.positions)
      grid.Extend(glm::dvec2(q) + job.mesh.mesh.originXY);
    double length = 0.0;
    size_t points = 0, offEdge = 0;
    for (const lines::StrokeSet::Stroke& st : c.strokes) {
      if (st.cls != lines::StrokeClass::Silhouette) continue;
      for (uint32_t k = st.first; k < st.first + st.count; ++k) {
        glm::dvec2 crs = glm::dvec2(c.world[k]) + job.mesh.mesh.originXY;
        double toEdge = std::min({std::abs(crs.x - grid.min.x), std::abs(crs.x - grid.max.x),
                                  std::abs(crs.y - grid.min.y), std::abs(crs.y - grid.max.y)});
        ++points;
        offEdge += toEdge > 1e-6;
        if (k + 1 < st.first + st.count) length += glm::length(c.world[k + 1] - c.world[k]);
      }
    }
    ASSERT_GT(points, 4u);
    EXPECT_EQ(offEdge, 0u);
    // The perimeter on the ground (the plane rises 5 cm a metre eastwards).
    const glm::dvec2 size = grid.max - grid.min;
    EXPECT_NEAR(length, 2 * size.y + 2 * size.x * std::sqrt(1 + 0.05 * 0.05), 1e-6 * size.x);
  }
  // Cropped inside the raster, the grid's edge is not the data's: no outline.
  s.grid.extentCrs = terrain::Box2{{500200, 4000200}, {501000, 4001000}};
  scene::DrawingJob cropped = scene::BuildDrawingJob(s);
  for (const lines::StrokeSet::Stroke& st : cropped.drawing.candidates.strokes)
    EXPECT_NE(st.cls, lines::StrokeClass::Silhouette);
}

TEST(DemIngest, CrsWithoutANameIsDescribedByItsDefinition) {
  // A user-defined transverse Mercator whose WKT names nothing ("unnamed", as
  // many GeoTIFF writers leave it): messages once said "in unnamed".
  test::ScratchDir dir;
  const std::string path = dir.File("unnamed.tif");
  test::WriteGeoTiff(path, 8, 8, 330000, 4117000, 30, 0, std::vector<float>(64, 1500.0f));
  {
    OGRSpatialReference srs;
    srs.SetProjCS("unnamed");
    srs.SetWellKnownGeogCS("WGS84");
    srs.SetTM(0, -112.25, 0.9996, 500000, 0);
    srs.SetLinearUnits(SRS_UL_METER, 1.0);
    std::unique_ptr<GDALDataset> ds(
        GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_UPDATE));
    ASSERT_TRUE(ds);
    ASSERT_EQ(ds->SetSpatialRef(&srs), CE_None);
  }
  terrain::Dem dem = terrain::Dem::Open(test::DemAt(path));
  const std::string& name = dem.info().crsName;
  EXPECT_EQ(name.rfind("a CRS with no name (+proj=tmerc +lat_0=0 +lon_0=-112.25 ", 0), 0u) << name;
  EXPECT_NE(name.find("+units=m"), std::string::npos) << name;
  EXPECT_EQ(name.find("unnamed"), std::string::npos) << name;
  // A named one keeps its name and code.
  EXPECT_EQ(terrain::Dem::Open(test::BundledDem("data/zion_srtm.tif"))
                .info()
                .crsName.find("a CRS with no name"),
            std::string::npos);
}

TEST(DemIngest, LonLatViewpointIsTheUtmOne) {
  terrain::Dem dem = terrain::Dem::Open(test::BundledDem("data/zion_srtm.tif"));
  terrain::ViewParams v;
  v.elevationM = 2835;
  scene::ViewPlacement p;
  // gdaltransform -s_srs EPSG:32612 -t_srs EPSG:4326 of the paper's 330249 E, 4116000 N.
  p.lonLat = glm::dvec2(-112.91212270892, 37.1750188833602);
  terrain::ViewParams r = scene::ResolveView(v, p, dem);
  EXPECT_NEAR(r.eastingM, 330249.0, 0.01);
  EXPECT_NEAR(r.northingM, 4116000.0, 0.01);
}

TEST(DemIngest, LookAtAndHeightAboveGroundSetTheView) {
  terrain::Dem dem = terrain::Dem::Open(test::BundledDem("data/zion_srtm.tif"));
  terrain::ViewParams v;
  v.eastingM = 330249;
  v.northingM = 4116000;
  v.verticalExaggeration = 1.5;
  scene::ViewPlacement p;
  p.heightAboveGroundM = 500;
  p.lookAt = glm::dvec2(320754, 4120080);  // the West Temple, in UTM
  terrain::ViewParams r = scene::ResolveView(v, p, dem);
  double ground = *dem.ElevationAt({330249, 4116000}) * 1.5;
  EXPECT_NEAR(r.elevationM, ground + 500, 1e-9);
  const double kDeg = 180.0 / std::numbers::pi;
  EXPECT_NEAR(r.azimuthDeg, 360.0 + std::atan2(320754.0 - 330249, 4120080.0 - 4116000) * kDeg,
              1e-9);
  double target = *dem.ElevationAt({320754, 4120080}) * 1.5;
  double run = std::hypot(320754.0 - 330249, 4120080.0 - 4116000);
  EXPECT_NEAR(r.altitudeDeg, std::atan2(target - r.elevationM, run) * kDeg, 1e-9);
  // The same point in degrees gives the same angles.
  scene::ViewPlacement q = p;
  q.lookAt = glm::dvec2(-113.02, 37.21);
  terrain::ViewParams rq = scene::ResolveView(v, q, dem);
  EXPECT_NEAR(rq.azimuthDeg, r.azimuthDeg, 0.1);
}

TEST(DemIngest, SceneKeysForPlacementAreValidated) {
  std::string dem = SourcePath("data/zion_srtm.tif");
  auto scene = [&](const std::string& view) {
    return "[dem]\npath = \"" + dem + "\"\n[view]\n" + view;
  };
  scene::Scene ok =
      scene::ParseScene(scene("lon = -112.9\nlat = 37.17\nheight_above_ground_m = 300\n"
                              "look_at = [-113.02, 37.21]\n"),
                        "t.toml");
  EXPECT_TRUE(ok.placement.lonLat && ok.placement.lookAt && ok.placement.heightAboveGroundM);
  for (const auto& [text, key] : std::vector<std::pair<std::string, std::string>>{
           {"lon = -112.9\nelevation_m = 3000\n", "view.lat"},
           {"lon = -112.9\nlat = 37.1\neasting_m = 1\nelevation_m = 3000\n", "view.easting_m"},
           {"easting_m = 1\nnorthing_m = 2\n", "view.elevation_m"},
           {"easting_m = 1\nnorthing_m = 2\nelevation_m = 3\nheight_above_ground_m = 4\n",
            "view.elevation_m"},
           {"easting_m = 1\nnorthing_m = 2\nelevation_m = 3\nlook_at = [1, 2]\nazimuth_deg = 5\n",
            "view.azimuth_deg"}}) {
    ErrorKind kind{};
    std::string msg = ErrorOf([&] { scene::ParseScene(scene(text), "t.toml"); }, &kind);
    EXPECT_EQ(kind, ErrorKind::Usage) << text;
    EXPECT_NE(msg.find(key), std::string::npos) << msg;
  }
  ErrorKind kind{};
  std::string msg = ErrorOf(
      [&] {
        scene::ParseScene(
            "[dem]\npath = \"" + dem +
                "\"\nvertical_unit = \"furlong\"\n[view]\neasting_m = 1\nnorthing_m = "
                "2\nelevation_m = 3\n",
            "t.toml");
      },
      &kind);
  EXPECT_NE(msg.find("dem.vertical_unit"), std::string::npos) << msg;
}

TEST(DemIngest, ExtendsReplacesTheBasesOtherWayOfPlacingTheView) {
  test::ScratchDir dir;
  dir.Write("base.toml", "extends = \"" + SourcePath("scenes/fig13.toml") +
                             "\"\n[view]\nlon = -112.9\nlat = 37.17\n"
                             "height_above_ground_m = 300\nlook_at = [-113.02, 37.21]\n");
  // The base's lon/lat, height and look-at replace fig13's easting, elevation and angles.
  scene::Scene base = scene::LoadScene(dir.File("base.toml"));
  EXPECT_TRUE(base.placement.lonLat && base.placement.heightAboveGroundM && base.placement.lookAt);
  // A plain view over it (a saved preview) replaces them in turn.
  std::string child = dir.Write("child.toml",
                                "extends = \"base.toml\"\n[view]\neasting_m = 330000.5\n"
                                "northing_m = 4116100.25\nelevation_m = 2900\nazimuth_deg = 290\n"
                                "altitude_deg = -1.5\n");
  scene::Scene s = scene::LoadScene(child);
  EXPECT_FALSE(s.placement.lonLat || s.placement.heightAboveGroundM || s.placement.lookAt);
  EXPECT_EQ(s.view.eastingM, 330000.5);
  EXPECT_EQ(s.view.northingM, 4116100.25);
  EXPECT_EQ(s.view.elevationM, 2900.0);
  EXPECT_EQ(s.view.azimuthDeg, 290.0);
  EXPECT_EQ(s.view.altitudeDeg, -1.5);
  // Both ways in one file is still a conflict, naming the key.
  std::string both = dir.Write("both.toml",
                               "extends = \"base.toml\"\n[view]\nlon = -112.9\n"
                               "lat = 37.1\neasting_m = 1\nnorthing_m = 2\n");
  ErrorKind kind{};
  std::string msg = ErrorOf([&] { scene::LoadScene(both); }, &kind);
  EXPECT_EQ(kind, ErrorKind::Usage);
  EXPECT_NE(msg.find(both + ":5: view.easting_m conflicts"), std::string::npos) << msg;
}

TEST(DemIngest, StarterSceneFramesTheDemAndRoundTrips) {
  std::string dem = SourcePath("data/mongon_aster_dem.tif");
  std::string text = scene::StarterSceneText(dem, std::nullopt);
  EXPECT_NE(text.find("azimuth_deg = 315.00"), std::string::npos) << text;
  EXPECT_NE(text.find("altitude_deg = -30.00"), std::string::npos);
  test::ScratchDir dir;
  std::string toml = dir.File("starter.toml");
  { std::ofstream(toml) << text; }
  scene::DrawingJob fromDem = scene::BuildDrawingJob(scene::StarterScene(dem, std::nullopt));
  scene::DrawingJob fromScene = scene::BuildDrawingJob(scene::LoadScene(toml));
  lines::SvgParams svg;
  EXPECT_EQ(lines::EncodeSvg(fromDem.drawing.visible, svg),
            lines::EncodeSvg(fromScene.drawing.visible, svg));
  // The whole DEM is in the frame: every footprint corner projects inside the image.
  const terrain::Camera& cam = fromDem.mesh.camera;
  for (const glm::dvec2& p : fromDem.mesh.dem.footprint) {
    for (double z : {fromDem.mesh.dem.zMinM, fromDem.mesh.dem.zMaxM}) {
      terrain::ScreenPoint sp = cam.Project(glm::dvec3(p - cam.originXY(), z * 1.5));
      EXPECT_GT(sp.px.x, 0);
      EXPECT_LT(sp.px.x, cam.width());
      EXPECT_GT(sp.px.y, 0);
      EXPECT_LT(sp.px.y, cam.height());
    }
  }
  EXPECT_GT(fromDem.drawing.visible.strokes.size(), 100u);
  // Pen first (issue 22): hachures for the default machine's pen, on its page, lit from the view.
  const machine::MachineProfile m = machine::LoadMachine(machine::DefaultMachinePath());
  const scene::Scene s = scene::LoadScene(toml);
  EXPECT_NE(text.find("method = \"hachures\""), std::string::npos) << text;
  EXPECT_NE(text.find("light = \"view\""), std::string::npos) << text;
  EXPECT_EQ(s.hachures.method, lines::DrawMethod::Hachures);
  EXPECT_EQ(s.style.light, lines::LightMode::View);
  EXPECT_EQ(s.hachures.penWidthMm, m.penWidthMm);
  EXPECT_EQ(s.hachures.maxTone, lines::HachureParams{}.maxTone);
  EXPECT_NEAR(cam.pageWidthMm(), m.areaWidthMm - 2 * m.marginMm, 0.01);
  EXPECT_GT(fromDem.drawing.hachures.lines, 100u);
  // One key away: the paper's drainage form lines.
  scene::Scene drainage = scene::ParseScene(text + "\n", toml);
  drainage.hachures.method = lines::DrawMethod::Drainage;
  EXPECT_GT(scene::BuildDrawingJob(drainage).drawing.formLines.drawnEdges, 1000u);
}

}  // namespace
}  // namespace penrelief

namespace penrelief {
namespace {

TEST(DemIngest, TheStarterSceneOfARegionMostlyOutsideItsBorderDraws) {
  // lux_elev.tif is Luxembourg with nodata outside its border: its starter
  // view is 51% void, all of it outside the surface. It draws, and the
  // outline follows the border.
  const std::string dem = SourcePath("data/lux_elev.tif");
  scene::DrawingJob job = scene::BuildDrawingJob(scene::StarterScene(dem, std::nullopt));
  EXPECT_GT(job.mesh.terrain.voidFractionInView, 0.5);
  EXPECT_GT(job.mesh.terrain.outsideNodes, 1000u);
  EXPECT_GT(job.drawing.visible.strokes.size(), 50u);
}

TEST(DemIngest, OneAbsurdElevationDoesNotSwampARender) {
  // Issue 14: one cell of 1e6 m made 2.56M facets for a 64 x 40 px view.
  test::ScratchDir dir;
  std::string p = dir.File("spike.tif");
  std::vector<float> v(100 * 100);
  for (int r = 0; r < 100; ++r)
    for (int c = 0; c < 100; ++c) v[r * 100 + c] = static_cast<float>(300 + c + r);
  v[40 * 100 + 50] = 1e6f;
  test::WriteGeoTiff(p, 100, 100, 500000, 4001000, 10, 32612, v);
  scene::Scene s =
      test::SceneOver(p, 20, test::LookFrom({500500, 4000100, 2000}, 0, -20, 60, {64, 40}));
  scene::MeshJob job = scene::BuildMeshJob(s);
  EXPECT_TRUE(AnyContains(job.warnings, "dem.drop_spikes"));
  EXPECT_TRUE(AnyContains(job.warnings, "coarsened"));
  // Within the budget (4 x 64 x 40) but for the floor of one quad per live block.
  EXPECT_LT(job.mesh.FacetCount(),
            4u * 64 * 40 + 2u * static_cast<size_t>(job.tessellation.patches));
  s.dem.dropSpikes = true;
  scene::MeshJob dropped = scene::BuildMeshJob(s);
  EXPECT_FALSE(AnyContains(dropped.warnings, "coarsened"));
  EXPECT_LT(dropped.dem.zMaxM, 600.0);
}

}  // namespace
}  // namespace penrelief
