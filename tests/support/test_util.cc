#include "tests/support/test_util.h"

#include <fcntl.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include "core/error.h"
#include "tests/support/served.h"

namespace penrelief::test {

std::string SourcePath(const std::string& relative) {
  return std::string(PENRELIEF_SOURCE_DIR) + "/" + relative;
}

terrain::DemSource DemAt(const std::string& path) {
  terrain::DemSource s;
  s.path = path;
  return s;
}

terrain::DemSource BundledDem(const std::string& relative) {
  return DemAt(SourcePath(relative));
}

scene::Scene SceneOver(const std::string& demPath, double spacingM,
                       const terrain::ViewParams& view) {
  scene::Scene s;
  s.dem.path = demPath;
  s.grid.spacingM = spacingM;
  s.view = view;
  return s;
}

scene::Scene SmallFig13() {
  scene::Scene scene = scene::LoadScene(SourcePath("scenes/fig13.toml"));
  scene.view.widthPx = 320;
  scene.view.heightPx = 200;
  return scene;
}

void ExpectSceneRefused(const std::string& text) {
  try {
    scene::ParseScene(text, "s.toml");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.exitCode(), 2) << e.what();
  }
}

ScratchDir::ScratchDir() {
  std::string tmpl = (std::filesystem::temp_directory_path() / "penrelief_test_XXXXXX").string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  path_ = mkdtemp(buf.data());
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string ScratchDir::Write(const std::string& name, const std::string& text) const {
  std::string p = File(name);
  std::ofstream(p) << text;
  return p;
}

void WriteGeoTiff(const std::string& path, int nx, int ny, double x0, double y0, double cell,
                  int epsg, const std::vector<float>& values, std::optional<double> nodata,
                  const std::string& unit) {
  GDALAllRegister();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  std::unique_ptr<GDALDataset> ds(drv->Create(path.c_str(), nx, ny, 1, GDT_Float32, nullptr));
  double gt[6] = {x0, cell, 0, y0, 0, -cell};
  ds->SetGeoTransform(gt);
  if (epsg) {
    OGRSpatialReference srs;
    srs.importFromEPSG(epsg);
    ds->SetSpatialRef(&srs);
  }
  GDALRasterBand* band = ds->GetRasterBand(1);
  if (nodata) band->SetNoDataValue(*nodata);
  if (!unit.empty()) band->SetUnitType(unit.c_str());
  std::vector<float> copy = values;
  if (band->RasterIO(GF_Write, 0, 0, nx, ny, copy.data(), nx, ny, GDT_Float32, 0, 0) != CE_None)
    std::abort();
}

void WriteGeoTiffOf(const std::string& path, int nx, int ny, double x0, double y0, double cell,
                    int epsg, const std::function<double(double, double)>& f) {
  std::vector<float> v(static_cast<size_t>(nx) * ny);
  for (int r = 0; r < ny; ++r)
    for (int c = 0; c < nx; ++c)
      v[static_cast<size_t>(r) * nx + c] =
          static_cast<float>(f(x0 + (c + 0.5) * cell, y0 - (r + 0.5) * cell));
  WriteGeoTiff(path, nx, ny, x0, y0, cell, epsg, v);
}

terrain::BSplineSurface SurfaceOf(int nx, int ny, double spacing,
                                  const std::function<double(double, double)>& f) {
  terrain::ControlNet net;
  for (int i = 0; i < nx; ++i) net.xs.push_back(i * spacing);
  for (int j = 0; j < ny; ++j) net.ys.push_back(j * spacing);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) net.z.push_back(f(net.xs[i], net.ys[j]));
  return terrain::BSplineSurface(net);
}

RunResult RunPenrelief(const std::vector<std::string>& args, double timeoutS) {
  ScratchDir tmp;
  std::string outPath = tmp.File("stdout"), errPath = tmp.File("stderr");
  pid_t pid = fork();
  if (pid == 0) {
    if (chdir(PENRELIEF_SOURCE_DIR) != 0) _exit(127);
    int in = open("/dev/null", O_RDONLY);
    if (in >= 0) dup2(in, 0);
    if (timeoutS > 0) alarm(static_cast<unsigned>(std::ceil(timeoutS)));
    FILE* o = freopen(outPath.c_str(), "w", stdout);
    FILE* e = freopen(errPath.c_str(), "w", stderr);
    (void)o;
    (void)e;
    ExecPenrelief(args);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  RunResult r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  r.out = slurp(outPath);
  r.err = slurp(errPath);
  return r;
}

bool FileExists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

}  // namespace penrelief::test
