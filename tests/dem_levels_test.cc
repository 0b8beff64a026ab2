// Big inputs as users have them (issue 23): tiled, compressed GeoTIFFs with
// and without overviews, a VRT mosaic of real tiles cut from N57E011.hgt, a
// Cloud-Optimized GeoTIFF through a GDAL virtual file system, a damaged
// overview and a missing tile; each read at the resolution the grid needs.
#include <gdal_priv.h>
#include <gdal_utils.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/format.h"
#include "render/scene/pipeline.h"
#include "render/terrain/dem.h"
#include "render/terrain/graded_grid.h"
#include "render/terrain/terrain.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

using test::ScratchDir;
using test::SourcePath;

// A wide Gaussian hill on a tilted plane, metres, over an 8 km square in UTM 33N.
constexpr double kX0 = 500000.0, kY0 = 4008000.0, kCell = 5.0;
constexpr int kCells = 1600;
double Hill(double x, double y) {
  const double dx = x - (kX0 + 4000.0), dy = y - (kY0 - 4000.0);
  return 300.0 + 0.01 * dx + 500.0 * std::exp(-(dx * dx + dy * dy) / (2.0 * 1500.0 * 1500.0));
}

// Runs a GDAL utility's argument list (as on its command line) through the library.
template <typename Options, typename NewFn, typename FreeFn, typename RunFn>
void RunUtility(const std::vector<std::string>& args, NewFn make, FreeFn release, RunFn run) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  Options* opt = make(argv.data(), nullptr);
  ASSERT_NE(opt, nullptr);
  int usageError = 0;
  GDALDatasetH out = run(opt, &usageError);
  release(opt);
  ASSERT_NE(out, nullptr);
  GDALClose(out);
}

// gdal_translate SRC DST ARGS...
void Translate(const std::string& src, const std::string& dst,
               const std::vector<std::string>& args) {
  GDALAllRegister();
  GDALDatasetH in = GDALOpen(src.c_str(), GA_ReadOnly);
  ASSERT_NE(in, nullptr) << src;
  RunUtility<GDALTranslateOptions>(
      args, GDALTranslateOptionsNew, GDALTranslateOptionsFree,
      [&](GDALTranslateOptions* o, int* err) { return GDALTranslate(dst.c_str(), in, o, err); });
  GDALClose(in);
}

// gdaladdo -r average FILE 2 4 8 16
void AddOverviews(const std::string& path) {
  GDALDatasetH ds = GDALOpen(path.c_str(), GA_Update);
  ASSERT_NE(ds, nullptr);
  int levels[] = {2, 4, 8, 16};
  ASSERT_EQ(GDALBuildOverviews(ds, "AVERAGE", 4, levels, 0, nullptr, nullptr, nullptr), CE_None);
  GDALClose(ds);
}

// The hill as a tiled, DEFLATE-compressed GeoTIFF, with overviews when asked.
std::string HillTiff(const ScratchDir& dir, bool overviews) {
  const std::string plain = dir.File("hill_plain.tif");
  if (!test::FileExists(plain))
    test::WriteGeoTiffOf(plain, kCells, kCells, kX0, kY0, kCell, 32633, Hill);
  const std::string tiled = dir.File(overviews ? "hill_ovr.tif" : "hill_tiled.tif");
  Translate(plain, tiled, {"-co", "TILED=YES", "-co", "COMPRESS=DEFLATE"});
  if (overviews) AddOverviews(tiled);
  return tiled;
}

// The largest height error of a grid against the hill at its nodes.
double WorstError(const terrain::ControlGrid& g) {
  double worst = 0.0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      glm::dvec2 p = g.NodeXY(i, j);
      worst = std::max(worst, std::abs(g.at(i, j) - Hill(p.x, p.y)));
    }
  return worst;
}

// 39 x 39 nodes 200 m apart over the hill.
const glm::dvec2 kGridOrigin(kX0 + 100.0, kY0 - 8000.0 + 100.0);
// GDAL's warp filters with a kernel as wide as the nodes are apart (a
// triangle of +-200 m when it interpolates, a 200 m box when it averages),
// so a node is off the hill by up to its curvature (500 m / 1500^2 m) times
// the kernel's variance per axis, 200^2 / 6 m^2 over both, plus a quarter of
// a metre for the level's own 80 m or 100 m filter. (The B-spline through
// these nodes smooths the peak by more: curvature times 200^2 / 3.)
const double kFilterError = 500.0 / (1500.0 * 1500.0) * 200.0 * 200.0 / 6.0 + 0.25;

TEST(DemLevels, OverviewsAreReadAtTheResolutionTheGridNeeds) {
  ScratchDir dir;
  terrain::Dem dem = terrain::Dem::Open(test::DemAt(HillTiff(dir, true)));
  ASSERT_EQ(dem.info().overviewResolutionsM.size(), 4u);
  EXPECT_NEAR(dem.info().overviewResolutionsM[3], 80.0, 1e-9);
  terrain::ReadReport r;
  terrain::ControlGrid g = dem.Resample(kGridOrigin, 39, 39, 200.0, &r);
  // Two source pixels per node spacing: 100 m asked, the 80 m overview is the coarsest that fine.
  EXPECT_EQ(r.overview, 3);
  EXPECT_NE(r.level.find("overview 4"), std::string::npos) << r.level;
  EXPECT_NEAR(r.readResolutionM, 80.0, 1e-9);
  EXPECT_LT(r.cellsRead, static_cast<size_t>(kCells) * kCells / 100);
  EXPECT_LT(WorstError(g), kFilterError);
  // Finer grids read finer levels.
  dem.Resample(kGridOrigin, 60, 60, 40.0, &r);
  EXPECT_NEAR(r.levelResolutionM, 20.0, 1e-9);
  dem.Resample(kGridOrigin + 1000.0, 50, 50, 10.0, &r);
  EXPECT_EQ(r.overview, -1);
  EXPECT_TRUE(r.warnings.empty());
}

TEST(DemLevels, WithoutOverviewsRowsAndColumnsAreDecimatedNotReadWhole) {
  ScratchDir dir;
  terrain::Dem dem = terrain::Dem::Open(test::DemAt(HillTiff(dir, false)));
  EXPECT_TRUE(dem.info().overviewResolutionsM.empty());
  terrain::ReadReport r;
  terrain::ControlGrid g = dem.Resample(kGridOrigin, 39, 39, 200.0, &r);
  EXPECT_EQ(r.overview, -1);
  EXPECT_NEAR(r.readResolutionM, 100.0, 1e-9);
  // Every twentieth row of the window, each read once.
  EXPECT_LT(r.cellsRead, static_cast<size_t>(kCells) * kCells / 15);
  EXPECT_LT(WorstError(g), kFilterError);
}

// Overwrites the start of every block of overview `k` (0-based) of a tiled GeoTIFF with garbage.
void DamageOverview(const std::string& path, int k) {
  std::vector<std::pair<long, long>> blocks;
  {
    GDALDataset* ds = GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY);
    ASSERT_NE(ds, nullptr);
    GDALRasterBand* ov = ds->GetRasterBand(1)->GetOverview(k);
    int bx = 0, by = 0;
    ov->GetBlockSize(&bx, &by);
    for (int y = 0; y * by < ov->GetYSize(); ++y)
      for (int x = 0; x * bx < ov->GetXSize(); ++x) {
        std::string key = "BLOCK_OFFSET_" + std::to_string(x) + "_" + std::to_string(y);
        const char* off = ov->GetMetadataItem(key.c_str(), "TIFF");
        key = "BLOCK_SIZE_" + std::to_string(x) + "_" + std::to_string(y);
        const char* size = ov->GetMetadataItem(key.c_str(), "TIFF");
        ASSERT_TRUE(off && size);
        blocks.push_back({std::atol(off), std::atol(size)});
      }
    GDALClose(ds);
  }
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  for (auto [off, size] : blocks) {
    f.seekp(off);
    for (long b = 0; b < std::min(size, 64l); ++b) f.put(static_cast<char>(0xA5));
  }
}

TEST(DemLevels, ADamagedOverviewFallsBackToADecimatedReadWithAWarning) {
  ScratchDir dir;
  const std::string path = HillTiff(dir, true);
  DamageOverview(path, 3);
  terrain::Dem dem = terrain::Dem::Open(test::DemAt(path));
  terrain::ReadReport r;
  terrain::ControlGrid g = dem.Resample(kGridOrigin, 39, 39, 200.0, &r);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find(path), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("overview 4"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("decimated"), std::string::npos) << r.warnings[0];
  EXPECT_NEAR(r.levelResolutionM, 40.0, 1e-9);  // the next finer overview, every other pixel
  EXPECT_NEAR(r.readResolutionM, 80.0, 1e-9);
  EXPECT_LT(WorstError(g), kFilterError);
  // The damaged level is not tried again.
  dem.Resample(kGridOrigin, 39, 39, 200.0, &r);
  EXPECT_TRUE(r.warnings.empty());
}

TEST(DemLevels, ACloudOptimizedGeoTiffIsReadThroughAVirtualFileSystem) {
  ScratchDir dir;
  test::WriteGeoTiffOf(dir.File("hill.tif"), kCells, kCells, kX0, kY0, kCell, 32633, Hill);
  const std::string cog = "/vsimem/penrelief_dem_levels/hill_cog.tif";
  Translate(dir.File("hill.tif"), cog, {"-of", "COG", "-co", "COMPRESS=DEFLATE"});
  terrain::Dem dem = terrain::Dem::Open(test::DemAt(cog));
  EXPECT_EQ(dem.info().driver, "GTiff");
  ASSERT_FALSE(dem.info().overviewResolutionsM.empty());
  terrain::ReadReport r;
  terrain::ControlGrid g = dem.Resample(kGridOrigin, 39, 39, 200.0, &r);
  EXPECT_GE(r.overview, 0);
  EXPECT_LT(r.cellsRead, static_cast<size_t>(kCells) * kCells / 10);
  EXPECT_LT(WorstError(g), kFilterError);
  VSIUnlink(cog.c_str());
  // A path that no file system holds is a data error naming it.
  try {
    terrain::Dem::Open(test::DemAt("/vsimem/penrelief_dem_levels/none.tif"));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("none.tif: no such file"), std::string::npos) << e.what();
  }
}

// gdalbuildvrt ARGS OUT TILES...
void BuildVrt(const std::string& out, const std::vector<std::string>& tiles,
              std::vector<std::string> args) {
  std::vector<const char*> names;
  for (const std::string& t : tiles) names.push_back(t.c_str());
  RunUtility<GDALBuildVRTOptions>(args, GDALBuildVRTOptionsNew, GDALBuildVRTOptionsFree,
                                  [&](GDALBuildVRTOptions* o, int* err) {
                                    return GDALBuildVRT(out.c_str(), static_cast<int>(names.size()),
                                                        nullptr, names.data(), o, err);
                                  });
}

// N57E011.hgt cut into 4 x 4 GeoTIFF tiles (gdal_translate -srcwin) and
// mosaicked back (gdalbuildvrt): the tiles' paths, then the VRT's.
std::vector<std::string> CutIntoTiles(const ScratchDir& dir) {
  std::vector<std::string> tiles;
  const std::string hgt = SourcePath("data/N57E011.hgt");
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      tiles.push_back(dir.File("t_" + std::to_string(i) + "_" + std::to_string(j) + ".tif"));
      Translate(hgt, tiles.back(),
                {"-srcwin", std::to_string(300 * i), std::to_string(300 * j),
                 std::to_string(i == 3 ? 301 : 300), std::to_string(j == 3 ? 301 : 300)});
    }
  const std::string vrt = dir.File("mosaic.vrt");
  BuildVrt(vrt, tiles, {});
  tiles.push_back(vrt);
  return tiles;
}

scene::Scene AcrossN57(const std::string& dem) {
  scene::Scene s = scene::LoadScene(SourcePath("bench/scenes/n57e011_across.toml"));
  s.dem.path = dem;
  s.view.widthPx = 400;
  s.view.heightPx = 250;
  return s;
}

TEST(DemLevels, AVrtOfSixteenRealTilesIsTheSingleFile) {
  ScratchDir dir;
  std::vector<std::string> files = CutIntoTiles(dir);
  scene::MeshJob one = scene::BuildMeshJob(AcrossN57(SourcePath("data/N57E011.hgt")));
  scene::MeshJob vrt = scene::BuildMeshJob(AcrossN57(files.back()));
  EXPECT_EQ(vrt.dem.driver, "VRT");
  EXPECT_TRUE(vrt.dem.missingFiles.empty());
  EXPECT_EQ(vrt.dem.warnings.size(), one.dem.warnings.size());  // the zero strip in the south
  const terrain::ControlGrid &a = one.terrain.grid, &b = vrt.terrain.grid;
  ASSERT_EQ(a.nx, b.nx);
  ASSERT_EQ(a.ny, b.ny);
  EXPECT_EQ(a.origin, b.origin);
  for (size_t k = 0; k < a.z.size(); ++k) ASSERT_EQ(a.z[k], b.z[k]) << k;
  EXPECT_EQ(one.mesh.FacetCount(), vrt.mesh.FacetCount());
}

// The nodes of `dem` at `spacing` over the middle of its footprint, read at
// steps of 2, 3, 5 and 7 source pixels (N57E011 has 68 m cells), across the tiles' seams.
std::vector<terrain::ControlGrid> GridsOf(const std::string& path) {
  terrain::Dem dem = terrain::Dem::Open(test::DemAt(path));
  const terrain::Box2& box = dem.info().footprintBox;
  std::vector<terrain::ControlGrid> grids;
  for (double spacing : {300.0, 420.0, 700.0, 1000.0}) {
    const glm::dvec2 size = box.max - box.min;
    const glm::dvec2 origin = box.min + 0.1 * size;
    grids.push_back(dem.Resample(origin, static_cast<int>(0.8 * size.x / spacing),
                                 static_cast<int>(0.8 * size.y / spacing), spacing));
  }
  return grids;
}

void ExpectSameGrids(const std::vector<terrain::ControlGrid>& a,
                     const std::vector<terrain::ControlGrid>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t g = 0; g < a.size(); ++g) {
    ASSERT_EQ(a[g].z.size(), b[g].z.size()) << what;
    size_t same = 0;
    for (size_t k = 0; k < a[g].z.size(); ++k)
      same += a[g].z[k] == b[g].z[k] || (std::isnan(a[g].z[k]) && std::isnan(b[g].z[k]));
    EXPECT_EQ(same, a[g].z.size()) << what << ", spacing " << a[g].spacing;
  }
}

// A mosaic that only places whole tiles is read from the tiles themselves
// (mosaic_tiles); it must give what GDAL gives for the VRT, which is its
// copy as one GeoTIFF (gdal_translate VRT TIF), also where its tiles are of
// another type than its own, have a NODATA other than its nodata (float ones
// too), or leave a hole. One whose tiles overlap, or whose nodata is hidden,
// is left to GDAL.
TEST(DemLevels, AMosaicIsReadTileByTileExactlyAsGdalReadsTheVrt) {
  ScratchDir dir;
  std::vector<std::string> files = CutIntoTiles(dir);
  const std::string vrt = files.back();
  files.pop_back();
  const std::string asFloat = dir.File("float.vrt"), zeroVoid = dir.File("zero.vrt");
  {  // gdalbuildvrt 3.6 has no -ot: the band's type is set in its XML
    std::ifstream in(vrt);
    std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string from = "VRTRasterBand dataType=\"Int16\"";
    ASSERT_NE(xml.find(from), std::string::npos);
    xml.replace(xml.find(from), from.size(), "VRTRasterBand dataType=\"Float32\"");
    std::ofstream(asFloat) << xml;
  }
  BuildVrt(zeroVoid, files, {"-srcnodata", "0", "-vrtnodata", "-32768"});
  // A hole where a tile is left out reads as the mosaic's nodata.
  const std::string holed = dir.File("holed.vrt");
  std::vector<std::string> fifteen = files;
  fifteen.erase(fifteen.begin() + 6);
  BuildVrt(holed, fifteen, {});
  // Float tiles with a float NODATA, which GDAL compares with a tolerance: read through the VRT.
  std::vector<std::string> floats;
  for (size_t k = 0; k < 4; ++k) {
    floats.push_back(dir.File("f_" + std::to_string(k) + ".tif"));
    Translate(files[k], floats.back(), {"-ot", "Float32", "-a_nodata", "-3.4028235e+38"});
  }
  const std::string floatTiles = dir.File("float_tiles.vrt");
  BuildVrt(floatTiles, floats, {"-srcnodata", "0", "-vrtnodata", "-3.4028235e+38"});
  for (const auto& [path, tiles] : std::vector<std::pair<std::string, int>>{
           {vrt, 16}, {asFloat, 16}, {zeroVoid, 16}, {holed, 15}, {floatTiles, 4}}) {
    EXPECT_EQ(terrain::Dem::Open(test::DemAt(path)).info().mosaicTiles, tiles) << path;
    const std::string copy = path + ".tif";
    Translate(path, copy, {});
    EXPECT_EQ(terrain::Dem::Open(test::DemAt(copy)).info().mosaicTiles, 0);
    ExpectSameGrids(GridsOf(path), GridsOf(copy), path);
  }
  // The single file the tiles were cut from reads the same as their mosaic.
  ExpectSameGrids(GridsOf(vrt), GridsOf(SourcePath("data/N57E011.hgt")), "N57E011.hgt");
  // A hidden nodata value still fills the holes: GDAL reads such a mosaic.
  const std::string hidden = dir.File("hidden.vrt");
  BuildVrt(hidden, fifteen, {"-hidenodata"});
  EXPECT_EQ(terrain::Dem::Open(test::DemAt(hidden)).info().mosaicTiles, 0);
  // A tile over the others: which shows is the VRT's to say, so GDAL reads it.
  files.push_back(dir.File("over.tif"));
  Translate(SourcePath("data/N57E011.hgt"), files.back(), {"-srcwin", "450", "450", "300", "300"});
  const std::string over = dir.File("over.vrt");
  BuildVrt(over, files, {});
  EXPECT_EQ(terrain::Dem::Open(test::DemAt(over)).info().mosaicTiles, 0);
  const std::vector<terrain::ControlGrid> a = GridsOf(over), b = GridsOf(vrt);
  for (size_t g = 0; g < a.size(); ++g) {
    size_t same = 0;
    for (size_t k = 0; k < a[g].z.size(); ++k) same += a[g].z[k] == b[g].z[k];
    EXPECT_GT(same, a[g].z.size() * 99 / 100);  // GDAL's decimation differs at some seams
  }
}

TEST(DemLevels, AVrtWithAMissingTileDrawsTheRestAndNamesTheFile) {
  ScratchDir dir;
  std::vector<std::string> files = CutIntoTiles(dir);
  scene::MeshJob whole = scene::BuildMeshJob(AcrossN57(files.back()));
  const std::string gone = files[1 * 4 + 2];  // columns 300-599, rows 600-899
  std::filesystem::remove(gone);
  scene::Scene s = AcrossN57(files.back());
  scene::MeshJob job = scene::BuildMeshJob(s);
  std::string warning;
  for (const std::string& w : job.dem.warnings)
    if (w.find("missing") != std::string::npos) warning = w;
  EXPECT_NE(warning.find(gone), std::string::npos) << warning;
  EXPECT_NE(warning.find("1 of its 16 tiles is missing"), std::string::npos) << warning;
  ASSERT_EQ(job.dem.missingFiles, std::vector<std::string>{gone});
  EXPECT_GT(job.mesh.FacetCount(), 0u);
  // Nodes over the missing tile have no data and are cut away; the rest is as before.
  const terrain::ControlGrid& g = job.terrain.grid;
  ASSERT_EQ(g.z.size(), whole.terrain.grid.z.size());
  terrain::Dem dem = terrain::Dem::Open(s.dem);
  size_t cut = 0, same = 0, kept = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const size_t k = static_cast<size_t>(j) * g.nx + i;
      if (job.terrain.outside[k]) {
        ++cut;
        continue;
      }
      if (whole.terrain.outside[k]) continue;
      ++kept;
      same += g.z[k] == whole.terrain.grid.z[k];
    }
  EXPECT_GT(cut, job.terrain.outsideNodes / 2);
  EXPECT_GT(same, kept * 9 / 10);
  // Every tile gone is a data error naming one of them.
  for (size_t k = 0; k + 1 < files.size(); ++k) std::filesystem::remove(files[k]);
  try {
    terrain::Dem::Open(s.dem);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("none of its 16 tiles is there"), std::string::npos)
        << e.what();
  }
}

TEST(DemLevels, AViewOverTheNodeBudgetIsDrawnCoarserWithAWarningNamingTheLevel) {
  ScratchDir dir;
  terrain::Dem dem = terrain::Dem::Open(test::DemAt(HillTiff(dir, true)));
  terrain::ViewParams v = test::PageView({kX0 + 4000.0, kY0 - 9000.0, 2500.0}, 0.0, -20.0, 50.0);
  terrain::Camera camera(v, {kX0 + 4000.0, kY0 - 9000.0});
  terrain::GridParams params;
  params.spacingM = 5.0;
  params.maxNodes = 20'000;
  auto budgetWarning = [&](const terrain::TerrainModel& model) {
    EXPECT_LE(static_cast<double>(model.grid.nx) * model.grid.ny, params.maxNodes);
    for (const std::string& w : model.warnings)
      if (w.find("grid.max_nodes") != std::string::npos) return w;
    return std::string();
  };
  // One uniform spacing: the smallest power-of-two multiple that fits.
  params.levels = 1;
  terrain::TerrainModel uniform = terrain::BuildTerrain(dem, camera, params);
  EXPECT_DOUBLE_EQ(uniform.grid.spacing, 80.0);  // 5 m x 2^4
  std::string warning = budgetWarning(uniform);
  EXPECT_NE(warning.find("drawn at 80 m"), std::string::npos) << warning;
  EXPECT_NE(warning.find("overview"), std::string::npos) << warning;
  ASSERT_TRUE(uniform.surface);
  // Graded: larger nodes on screen first (20,000 nodes keep 5 m at the eye),
  // then, on a tighter budget, a coarser finest spacing, named.
  params.levels = 6;
  EXPECT_DOUBLE_EQ(terrain::BuildTerrain(dem, camera, params).grid.spacing, 5.0);
  params.maxNodes = 1000;
  terrain::TerrainModel graded = terrain::BuildTerrain(dem, camera, params);
  EXPECT_GT(graded.grid.spacing, 5.0);
  EXPECT_GT(graded.nodePx * 1.25, terrain::kMaxNodePx);  // as far as it goes
  warning = budgetWarning(graded);
  EXPECT_NE(warning.find("finest spacing of " + FormatNumber(graded.grid.spacing) + " m"),
            std::string::npos)
      << warning;
  EXPECT_NE(warning.find("overview"), std::string::npos) << warning;
  ASSERT_TRUE(graded.surface);
}

}  // namespace
}  // namespace penrelief
