// The penrelief binary on bad input: one line naming the input and the
// problem, exit 2 for usage errors and 1 for data errors, no output left.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/atomic_file.h"
#include "core/png_io.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

using test::RunPenrelief;
using test::ScratchDir;
using test::SourcePath;

// Appends rather than concatenating temporaries (GCC 12 warns falsely, PR 105329).
std::string Quoted(const std::string& s) {
  std::string q;
  q += '"';
  q += s;
  return q;
}

std::string ZionScene() {
  std::ifstream in(SourcePath("scenes/zion.toml"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  // Scenes written to scratch folders point at the bundled DEM by absolute path.
  return std::regex_replace(s, std::regex("\"\\.\\./data/"), Quoted(SourcePath("data/")));
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  size_t p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

struct BadCase {
  const char* name;
  int exitCode;
  const char* mustMention;
  std::function<std::string(const ScratchDir&)> scene;  // returns the scene path
};

void ExpectCleanFailure(const BadCase& c) {
  ScratchDir dir;
  std::string scene = c.scene(dir);
  std::string out = dir.File("mesh.ply"), png = dir.File("shaded.png");
  test::RunResult r = RunPenrelief({"mesh", scene, "-o", out, "--png", png});
  EXPECT_EQ(r.exitCode, c.exitCode) << c.name << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.name << ": " << r.err;
  EXPECT_NE(r.err.find("penrelief: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(c.mustMention), std::string::npos) << c.name << ": " << r.err;
  EXPECT_FALSE(test::FileExists(out)) << c.name;
  EXPECT_FALSE(test::FileExists(png)) << c.name;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << "left " << entry.path();
}

std::string WithDem(const ScratchDir& d, const std::string& demPath,
                    const std::string& extra = "") {
  std::string from = Quoted(SourcePath("data/zion_srtm.tif")), to = Quoted(demPath);
  from += '"';
  to += '"';
  to += extra;
  return d.Write("s.toml", Replace(ZionScene(), from, to));
}

const BadCase kCases[] = {
    {"missing scene", 2, "no such file", [](const ScratchDir& d) { return d.File("none.toml"); }},
    {"missing DEM", 1, "no_such.tif: no such file",
     [](const ScratchDir& d) { return WithDem(d, SourcePath("data/no_such.tif")); }},
    {"not a raster", 1, "not a raster",
     [](const ScratchDir& d) { return WithDem(d, SourcePath("scenes/zion.toml")); }},
    {"truncated USGS DEM", 1, "SainteHelens_truncated.dem: cannot read elevations",
     [](const ScratchDir& d) {
       return WithDem(d, SourcePath("data/derived/SainteHelens_truncated.dem"));
     }},
    {"no CRS, no cell size", 1, "dem.cell_size_m",
     [](const ScratchDir& d) { return WithDem(d, SourcePath("data/exampleDEM.txt")); }},
    {"viewpoint outside", 1, "outside the DEM",
     [](const ScratchDir& d) {
       return d.Write("s.toml", Replace(ZionScene(), "330249.0", "530249.0"));
     }},
    {"viewpoint below surface", 1, "below the terrain",
     [](const ScratchDir& d) {
       return d.Write("s.toml", Replace(ZionScene(), "= 2835.0", "= 1000.0"));
     }},
    {"field of view 0", 2, "view.fov_deg",
     [](const ScratchDir& d) {
       return d.Write("s.toml", Replace(ZionScene(), "fov_deg = 18.0", "fov_deg = 0"));
     }},
    {"field of view 180", 2, "view.fov_deg",
     [](const ScratchDir& d) {
       return d.Write("s.toml", Replace(ZionScene(), "fov_deg = 18.0", "fov_deg = 180"));
     }},
    {"field of view 200", 2, "(0, 180)",
     [](const ScratchDir& d) {
       return d.Write("s.toml", Replace(ZionScene(), "fov_deg = 18.0", "fov_deg = 200"));
     }},
    {"zero image width", 2, "view.width_px",
     [](const ScratchDir& d) {
       return d.Write("s.toml", Replace(ZionScene(), "width_px = 1600", "width_px = 0"));
     }},
    {"misspelt key", 2, "unknown key 'view.azimth_deg'",
     [](const ScratchDir& d) {
       return d.Write("s.toml", Replace(ZionScene(), "azimuth_deg = 295.0", "azimth_deg = 295.0"));
     }},
    {"unknown section", 2, "unknown key 'colour.ink'",
     [](const ScratchDir& d) { return d.Write("s.toml", ZionScene() + "\n[colour]\nink = 1\n"); }},
    {"grid of 3 nodes", 2, "at least 4 x 4",
     [](const ScratchDir& d) {
       return d.Write("s.toml", Replace(ZionScene(), "spacing_m = 50.0", "spacing_m = 5000.0"));
     }},
};

TEST(CliBadInput, EachCaseFailsCleanly) {
  for (const BadCase& c : kCases) {
    SCOPED_TRACE(c.name);
    ExpectCleanFailure(c);
  }
}

// Style parameters of Table 1 out of range, through the render command.
TEST(CliBadInput, StyleOutOfRange) {
  struct StyleCase {
    const char* line;
    const char* key;
  };
  for (StyleCase c : {StyleCase{"max_width_pt = 0", "style.max_width_pt"},
                      StyleCase{"max_width_pt = -1", "style.max_width_pt"},
                      StyleCase{"slope_weight = 1.5", "style.slope_weight"},
                      StyleCase{"slope_weight = -0.1", "style.slope_weight"},
                      StyleCase{"light_altitude_deg = 95", "style.light_altitude_deg"},
                      StyleCase{"light_altitude_deg = -5", "style.light_altitude_deg"}}) {
    SCOPED_TRACE(c.line);
    ScratchDir dir;
    std::string scene = dir.Write("s.toml", "extends = \"" + SourcePath("scenes/fig13.toml") +
                                                "\"\n[style]\n" + c.line + "\n");
    std::string out = dir.File("d.svg");
    test::RunResult r = RunPenrelief({"render", scene, "-o", out});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find(c.key), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("s.toml:3: " + std::string(c.key)), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(test::FileExists(out));
  }
}

TEST(CliRender, OutputInAMissingFolderIsRefused) {
  test::RunResult r = RunPenrelief({"render", "scenes/fig13.toml", "-o", "/nonexistent/d.svg"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("/nonexistent/d.svg"), std::string::npos) << r.err;
  ScratchDir dir;
  r = RunPenrelief(
      {"render", "scenes/fig13.toml", "-o", dir.File("d.svg"), "--png", "/nonexistent/d.png"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_FALSE(test::FileExists(dir.File("d.svg")))
      << "no output before every output path is checked";
}

TEST(CliRender, ViewThatSeesNoTerrainWritesAnEmptyDrawingWithAWarning) {
  ScratchDir dir;
  std::string scene = dir.Write("s.toml", "extends = \"" + SourcePath("scenes/fig13.toml") +
                                              "\"\n[view]\naltitude_deg = 60.0\n");
  test::RunResult r =
      RunPenrelief({"render", scene, "-o", dir.File("d.svg"), "--png", dir.File("d.png")});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no terrain"), std::string::npos) << r.err;
  std::string svg = penrelief::ReadFile(dir.File("d.svg"));
  EXPECT_NE(svg.find("inkscape:groupmode=\"layer\""), std::string::npos);
  EXPECT_EQ(svg.find("<path"), std::string::npos);
  EXPECT_TRUE(test::FileExists(dir.File("d.png")));
}

TEST(CliRender, Figure13WritesSvgPngStrokesAndStats) {
  ScratchDir dir;
  std::string scene = dir.Write("s.toml", "extends = \"" + SourcePath("scenes/fig13.toml") +
                                              "\"\n[view]\nwidth_px = 320\nheight_px = 200\n");
  test::RunResult r =
      RunPenrelief({"render", scene, "-o", dir.File("d.svg"), "--png", dir.File("d.png"),
                    "--strokes", dir.File("s.json"), "--stats", dir.File("st.json")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::string stats = penrelief::ReadFile(dir.File("st.json"));
  for (const char* key : {"\"mask\"", "\"form_lines\"", "\"visibility\"", "\"silhouettes\": {",
                          "\"length_mm\"", "\"strokes_visible\""})
    EXPECT_NE(stats.find(key), std::string::npos) << key << " in " << stats;
  std::string strokes = penrelief::ReadFile(dir.File("s.json"));
  EXPECT_NE(strokes.find("\"class\": \"form-lines\""), std::string::npos);
  penrelief::Image png = penrelief::DecodePng(penrelief::ReadFile(dir.File("d.png")), "d.png");
  EXPECT_EQ(png.width, 320);
  EXPECT_EQ(png.height, 200);
}

TEST(CliRender, TinyImagesAndOddPagesStillDraw) {
  for (const char* view :
       {"width_px = 1\nheight_px = 1\n",
        "width_px = 160\nheight_px = 100\npage_width_mm = 2000.0\npage_height_mm = 1.0\n"}) {
    SCOPED_TRACE(view);
    ScratchDir dir;
    std::string scene = dir.Write(
        "s.toml", "extends = \"" + SourcePath("scenes/fig13.toml") + "\"\n[view]\n" + view);
    test::RunResult r =
        RunPenrelief({"render", scene, "-o", dir.File("d.svg"), "--png", dir.File("d.png")});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    penrelief::Image png = penrelief::DecodePng(penrelief::ReadFile(dir.File("d.png")), "d.png");
    EXPECT_LE(std::max(png.width, png.height), 16384);
  }
}

TEST(CliRender, TwoOutputsOnOnePathAreRefused) {
  ScratchDir dir;
  test::RunResult r = RunPenrelief(
      {"render", "scenes/fig13.toml", "-o", dir.File("d.svg"), "--png", dir.File("d.svg")});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find("named for both"), std::string::npos) << r.err;
  EXPECT_FALSE(test::FileExists(dir.File("d.svg")));
}

TEST(CliRender, TheGlBackendRefusesAMapViewItWouldMask) {
  // The GL mask projects from the eye in perspective; an orthographic map
  // drawn through it lost three quarters of its lines. Refused, naming the key.
  ScratchDir dir;
  const std::string scene =
      dir.Write("map.toml", "extends = \"" + SourcePath("scenes/zion_map.toml") +
                                "\"\n[style]\nmethod = \"drainage\"\n");
  test::RunResult r = RunPenrelief({"render", scene, "-o", dir.File("m.svg"), "--backend", "gl"});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("view.projection = \"orthographic\""), std::string::npos) << r.err;
  EXPECT_FALSE(test::FileExists(dir.File("m.svg")));
}

TEST(CliDemo, RunsTheWholeChainIntoTheOutputFolder) {
  ScratchDir dir;
  test::RunResult r = RunPenrelief({"demo", "--out", dir.File("new/folder")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* f :
       {"plot_a4_hachures.svg", "plot_a4_hachures.png", "plot_a4_hachures_stats.json",
        "plot_a4_hachures.gcode", "plot_a4_hachures_ink.png", "plot_a4_hachures_plot.json"})
    EXPECT_TRUE(test::FileExists(dir.File(std::string("new/folder/") + f))) << f;
  // The simulator acknowledged every line and drew what the toolpath planned.
  std::string report = ReadFile(dir.File("new/folder/plot_a4_hachures_plot.json"));
  EXPECT_NE(report.find("\"error_replies\": 0"), std::string::npos) << report;
  EXPECT_NE(report.find("\"bytes_lost\": 0"), std::string::npos) << report;
  EXPECT_NE(r.out.find("starved"), std::string::npos);
}

TEST(CliBadInput, AllVoidDem) {
  ScratchDir dir;
  std::string dem = dir.File("void.tif");
  test::WriteGeoTiff(dem, 50, 50, -113.3, 37.6, 0.01, 4326, std::vector<float>(2500, -1.0f), -1.0);
  ExpectCleanFailure({"all void", 1, "void", [&](const ScratchDir& d) { return WithDem(d, dem); }});
}

TEST(CliBadInput, OutputInAMissingFolderIsRefusedBeforeWork) {
  test::RunResult r = RunPenrelief({"mesh", "scenes/zion.toml", "-o", "/nonexistent/dir/mesh.ply"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("/nonexistent/dir/mesh.ply"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

TEST(CliBadInput, UnknownOptionsAndCommands) {
  EXPECT_EQ(RunPenrelief({"mesh", "scenes/zion.toml", "-o", "/tmp/x.ply", "--colour"}).exitCode, 2);
  EXPECT_EQ(RunPenrelief({"mesh", "scenes/zion.toml"}).exitCode, 2);
  EXPECT_EQ(RunPenrelief({"frobnicate"}).exitCode, 2);
  EXPECT_EQ(RunPenrelief({}).exitCode, 2);
  EXPECT_EQ(RunPenrelief({"--help"}).exitCode, 0);
}

TEST(CliMesh, ZionSceneWritesPlyPreviewAndStats) {
  ScratchDir dir;
  std::string scene =
      dir.Write("s.toml", Replace(Replace(ZionScene(), "width_px = 1600", "width_px = 320"),
                                  "height_px = 1000", "height_px = 200"));
  test::RunResult r = RunPenrelief({"mesh", scene, "-o", dir.File("m.ply"), "--png",
                                    dir.File("m.png"), "--stats", dir.File("s.json")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(test::FileExists(dir.File("m.ply")));
  EXPECT_TRUE(test::FileExists(dir.File("m.png")));
  std::ifstream in(dir.File("s.json"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string stats = ss.str();
  EXPECT_NE(stats.find("\"crs\": \"WGS 84 / UTM zone 12N (EPSG:32612)\""), std::string::npos)
      << stats;
  EXPECT_NE(stats.find("\"tessellation_error_px\""), std::string::npos);
  EXPECT_NE(stats.find("\"topology\""), std::string::npos);
}

}  // namespace
}  // namespace penrelief
