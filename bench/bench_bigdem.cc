// Big DEMs (issue 23): N57E011 as users have it, at 30, 10 and 5 m in UTM
// 32N, as a tiled DEFLATE GeoTIFF, a Cloud-Optimized GeoTIFF and a VRT of 16
// tiles, drawn with bench/scenes/n57e011_across.toml's view. The files are
// derived here from data/N57E011.hgt with the GDAL commands of
// data/SOURCES.md (through GDAL's library, the same arguments), into --dems,
// once; they are not committed. Per file: DEM to SVG in-process (median of
// --runs), the ingest stage, and the peak RSS of one `penrelief render` process.
#include <sys/wait.h>
#include <unistd.h>

#include <gdal.h>
#include <gdal_utils.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "bench/bench.h"
#include "core/error.h"
#include "core/timer.h"
#include "render/lines/stroke_io.h"
#include "render/mesh/mesh_metrics.h"
#include "render/scene/pipeline.h"

namespace penrelief::bench {
namespace {

namespace fs = std::filesystem;

std::string LoadAverage() {
  std::ifstream f("/proc/loadavg");
  double one = 0;
  f >> one;
  return Fixed(one, 2);
}

// Runs `gdalwarp`, `gdal_translate` or `gdalbuildvrt` with these options on
// `inputs` through GDAL's library, writing to a temporary name renamed when done.
void RunGdal(const std::string& tool, std::vector<std::string> args,
             const std::vector<std::string>& inputs, const std::string& out) {
  std::printf("  %s", tool.c_str());
  for (const std::string& a : args) std::printf(" %s", a.c_str());
  for (const std::string& in : inputs) std::printf(" %s", fs::path(in).filename().c_str());
  std::printf(" %s\n", fs::path(out).filename().c_str());
  std::fflush(stdout);
  const std::string part = out + ".part" + fs::path(out).extension().string();
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<GDALDatasetH> src;
  for (const std::string& in : inputs) src.push_back(GDALOpen(in.c_str(), GA_ReadOnly));
  for (GDALDatasetH h : src)
    if (!h) ThrowData("penrelief_bench: cannot open " + inputs.front());
  int usage = 0;
  GDALDatasetH made = nullptr;
  if (tool == "gdalwarp") {
    GDALWarpAppOptions* o = GDALWarpAppOptionsNew(argv.data(), nullptr);
    made = GDALWarp(part.c_str(), nullptr, static_cast<int>(src.size()), src.data(), o, &usage);
    GDALWarpAppOptionsFree(o);
  } else if (tool == "gdal_translate") {
    GDALTranslateOptions* o = GDALTranslateOptionsNew(argv.data(), nullptr);
    made = GDALTranslate(part.c_str(), src[0], o, &usage);
    GDALTranslateOptionsFree(o);
  } else {
    GDALBuildVRTOptions* o = GDALBuildVRTOptionsNew(argv.data(), nullptr);
    made = GDALBuildVRT(part.c_str(), static_cast<int>(src.size()), src.data(), nullptr, o, &usage);
    GDALBuildVRTOptionsFree(o);
  }
  for (GDALDatasetH h : src) GDALClose(h);
  if (!made) ThrowData("penrelief_bench: " + tool + " failed for " + out);
  GDALClose(made);
  fs::rename(part, out);
}

// The derived files of data/SOURCES.md ("Derived at bench time"), made when missing.
void DeriveDems(const std::string& dir) {
  GDALAllRegister();
  fs::create_directories(dir + "/n57_5m_tiles");
  const std::string hgt = std::string(PENRELIEF_SOURCE_DIR) + "/data/N57E011.hgt";
  auto at = [&](const std::string& name) { return dir + "/" + name; };
  for (const char* r : {"30", "10", "5"}) {
    const std::string out = at(std::string("n57_") + r + "m.tif");
    if (!fs::exists(out))
      RunGdal("gdalwarp", {"-t_srs", "EPSG:32632", "-tr", r, r, "-r", "cubic"}, {hgt}, out);
  }
  const std::string m5 = at("n57_5m.tif");
  if (!fs::exists(at("n57_5m_tiled.tif")))
    RunGdal("gdal_translate", {"-co", "TILED=YES", "-co", "COMPRESS=DEFLATE"}, {m5},
            at("n57_5m_tiled.tif"));
  if (!fs::exists(at("n57_5m_cog.tif")))
    RunGdal("gdal_translate", {"-of", "COG", "-co", "COMPRESS=DEFLATE"}, {m5},
            at("n57_5m_cog.tif"));
  GDALDatasetH ds = GDALOpen(m5.c_str(), GA_ReadOnly);
  if (!ds) ThrowData("penrelief_bench: cannot open " + m5);
  const int w = GDALGetRasterXSize(ds), h = GDALGetRasterYSize(ds);
  GDALClose(ds);
  std::vector<std::string> tiles;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const int x0 = i * w / 4, y0 = j * h / 4;
      const int tw = (i + 1) * w / 4 - x0, th = (j + 1) * h / 4 - y0;
      const std::string tile =
          at("n57_5m_tiles/t_" + std::to_string(i) + "_" + std::to_string(j) + ".tif");
      if (!fs::exists(tile))
        RunGdal("gdal_translate",
                {"-srcwin", std::to_string(x0), std::to_string(y0), std::to_string(tw),
                 std::to_string(th)},
                {m5}, tile);
      tiles.push_back(tile);
    }
  if (!fs::exists(at("n57_5m_16.vrt"))) RunGdal("gdalbuildvrt", {}, tiles, at("n57_5m_16.vrt"));
}

// The across view's scene over `dem` at `spacing` (empty: the scene's 50 m),
// as a file (for the `render` process) and a value.
scene::Scene SceneOver(const std::string& dir, const std::string& name, const std::string& dem,
                       const std::string& spacing) {
  std::ifstream in(std::string(PENRELIEF_SOURCE_DIR) + "/bench/scenes/n57e011_across.toml");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const std::string from = "\"../../data/N57E011.hgt\"";
  s.replace(s.find(from), from.size(), "\"" + dem + "\"");
  const std::string grid = "spacing_m = 50.0";
  if (!spacing.empty()) s.replace(s.find(grid), grid.size(), "spacing_m = " + spacing);
  const std::string path = dir + "/" + name + ".toml";
  std::ofstream(path) << s;
  return scene::LoadScene(path);
}

// Runs `f` in a child process (so what GDAL allocates does not stay in the bench's own pages).
void InChild(const std::function<void()>& f) {
  std::fflush(stdout);
  pid_t pid = fork();
  if (pid == 0) {
    int rc = 0;
    try {
      f();
    } catch (const Error& e) {
      std::fprintf(stderr, "penrelief_bench: %s\n", e.what());
      rc = 1;
    }
    std::fflush(stdout);
    _exit(rc);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    ThrowData("penrelief_bench: deriving the big DEMs failed");
}

struct Case {
  const char* name;
  const char* file;
  const char* what;
  const char* spacing;  // grid.spacing_m, or empty for the scene's 50 m
};

// The grid and mesh of one case: nodes, levels, the spacing at the eye, the seen screen error.
struct Facts {
  terrain::ReadReport read;  // the finest level's
  size_t cellsRead = 0;      // over every level read
  std::string nodes, levels, eyeSpacing, error;
};

Facts FactsOf(const scene::Scene& scene, const scene::DrawingJob& job) {
  const terrain::TerrainModel& t = job.mesh.terrain;
  const terrain::ControlGrid& g = t.grid;
  Facts f;
  f.read = t.read;
  for (const terrain::ReadReport& r : t.levelReads) f.cellsRead += r.cellsRead;
  f.nodes = std::to_string(g.nx) + " x " + std::to_string(g.ny);
  f.levels = std::to_string(t.levelsUsed) + (t.nodePx > 0 ? ", " + Fixed(t.nodePx, 2) + " px" : "");
  const glm::ivec2 e = g.NearestNode({scene.view.eastingM, scene.view.northingM});
  const int i = std::min(e.x, g.nx - 2), j = std::min(e.y, g.ny - 2);
  f.eyeSpacing =
      Fixed(g.NodeX(i + 1) - g.NodeX(i), 0) + " x " + Fixed(g.NodeY(j + 1) - g.NodeY(j), 0);
  const mesh::ViewMeasure m =
      mesh::MeasureMeshInView(job.mesh.mesh, t.surface ? &*t.surface : nullptr, job.mesh.camera);
  f.error = Fixed(m.seenError.maxPx, 3);
  return f;
}

}  // namespace

void BenchBigDem(const Options& opt) {
  const std::string dir = opt.dems;
  InChild([&] { DeriveDems(dir); });
  Table t({"DEM", "grid.spacing_m", "cells", "file MB", "read from",
           "source cells read (all levels)", "grid nodes", "levels, node px",
           "spacing at the eye m", "max seen error px", "ingest s (median)",
           "DEM to SVG s (median)", "render peak RSS MB", "load before / after"});
  const Case cases[] = {
      {"n57_30m", "n57_30m.tif", "30 m GeoTIFF (gdalwarp)", ""},
      {"n57_10m", "n57_10m.tif", "10 m GeoTIFF (gdalwarp)", ""},
      {"n57_5m", "n57_5m.tif", "5 m GeoTIFF (gdalwarp)", ""},
      {"n57_5m_16", "n57_5m_16.vrt", "5 m, VRT of 16 tiles", ""},
      {"n57_5m_tiled", "n57_5m_tiled.tif", "5 m, tiled DEFLATE, no overviews", ""},
      {"n57_5m_cog", "n57_5m_cog.tif", "5 m, COG (DEFLATE, overviews)", ""},
      {"n57_5m_near", "n57_5m.tif", "5 m GeoTIFF, 5 m nodes near the eye", "5.0"},
  };
  // One render process each first, while the bench holds little memory.
  std::vector<double> peaks;
  for (const Case& c : cases) {
    SceneOver(dir, c.name, dir + "/" + c.file, c.spacing);
    peaks.push_back(
        RunPenrelief({"render", dir + "/" + c.name + ".toml", "-o", dir + "/" + c.name + ".svg"})
            .peakMb);
  }
  for (size_t k = 0; k < std::size(cases); ++k) {
    const Case& c = cases[k];
    const std::string dem = dir + "/" + c.file;
    scene::Scene scene = SceneOver(dir, c.name, dem, c.spacing);
    const std::string before = LoadAverage();
    std::vector<double> seconds, ingest;
    Facts facts;
    for (int run = 0; run < opt.runs; ++run) {
      Timer timer;
      scene::DrawingJob job = scene::BuildDrawingJob(scene);
      std::string svg = lines::EncodeSvg(job.drawing.visible, {});
      seconds.push_back(timer.Lap());
      ingest.push_back(job.mesh.times.ingest);
      if (run == 0) facts = FactsOf(scene, job);
    }
    const std::string after = LoadAverage();
    terrain::Dem opened = terrain::Dem::Open(scene.dem);
    const double cells = static_cast<double>(opened.info().width) * opened.info().height;
    std::uintmax_t bytes = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (e.is_regular_file() &&
          (e.path() == dem || (std::string(c.file).ends_with(".vrt") &&
                               e.path().parent_path().filename() == "n57_5m_tiles")))
        bytes += e.file_size();
    t.Add({c.what, Fixed(scene.grid.spacingM, 0), Fixed(cells / 1e6, 1) + " M",
           Fixed(bytes / 1e6, 0), facts.read.level, Fixed(facts.cellsRead / 1e6, 2) + " M",
           facts.nodes, facts.levels, facts.eyeSpacing, facts.error, Fixed(Median(ingest), 3),
           Fixed(Median(seconds), 3), peaks[k] < 0 ? "failed" : Fixed(peaks[k], 0),
           before + " / " + after});
  }
  Emit(opt, "bigdem",
       "Big DEMs: N57E011 across (bench/scenes/n57e011_across.toml's view, 300 m up, 1600 x "
       "1000), DEM to SVG in-process (median of " +
           std::to_string(opt.runs) + "), peak RSS of one `penrelief render`",
       t);
}

}  // namespace penrelief::bench
