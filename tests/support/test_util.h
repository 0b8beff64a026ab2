// Helpers shared by the tests: bundled data paths, scratch folders, synthetic
// GeoTIFFs written through real GDAL, and running the real binary.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "render/scene/scene.h"
#include "render/terrain/bspline.h"
#include "render/terrain/camera.h"
#include "render/terrain/dem.h"

namespace penrelief::test {

// A view `sizePx` wide and high from `eye` (easting, northing, elevation),
// looking along azimuth and altitude (degrees) with a horizontal field of
// view `fov`; the rest as ViewParams has it.
inline terrain::ViewParams LookFrom(glm::dvec3 eye, double azimuth, double altitude, double fov,
                                    glm::ivec2 sizePx) {
  terrain::ViewParams v;
  v.eastingM = eye.x;
  v.northingM = eye.y;
  v.elevationM = eye.z;
  v.azimuthDeg = azimuth;
  v.altitudeDeg = altitude;
  v.fovDeg = fov;
  v.widthPx = sizePx.x;
  v.heightPx = sizePx.y;
  return v;
}

// The same, 480 x 360 px on a 160 x 120 mm page.
inline terrain::ViewParams PageView(glm::dvec3 eye, double azimuth, double altitude, double fov) {
  terrain::ViewParams v = LookFrom(eye, azimuth, altitude, fov, {480, 360});
  v.pageWidthMm = 160;
  v.pageHeightMm = 120;
  return v;
}

// A file under the source tree, e.g. DataPath("data/zion_srtm.tif").
std::string SourcePath(const std::string& relative);

// A DEM source of the file at `path`, the rest as DemSource has it.
terrain::DemSource DemAt(const std::string& path);
// The same for a DEM under the source tree, e.g. BundledDem("data/zion_srtm.tif").
terrain::DemSource BundledDem(const std::string& relative);

// A scene of the DEM at `demPath` on a grid of `spacingM`, seen in `view`;
// the rest as Scene has it.
scene::Scene SceneOver(const std::string& demPath, double spacingM,
                       const terrain::ViewParams& view);

// The paper's Figure 13 scene (scenes/fig13.toml) at 320 x 200 px.
scene::Scene SmallFig13();

// Parsing the scene text must be refused as a usage error (exit status 2).
void ExpectSceneRefused(const std::string& text);

// A fresh empty folder for one test, removed with the object.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  // Writes text to a file in the folder and returns its path.
  std::string Write(const std::string& name, const std::string& text) const;

 private:
  std::string path_;
};

// Writes a single-band Float32 GeoTIFF through GDAL: nx x ny pixels, upper-left
// corner (x0, y0), square pixels of `cell` metres, CRS by EPSG code (0: none),
// values row-major from the north row, optional nodata.
void WriteGeoTiff(const std::string& path, int nx, int ny, double x0, double y0, double cell,
                  int epsg, const std::vector<float>& values, std::optional<double> nodata = {},
                  const std::string& unit = "");

// Writes a GeoTIFF of z = f(x, y) sampled at pixel centres.
void WriteGeoTiffOf(const std::string& path, int nx, int ny, double x0, double y0, double cell,
                    int epsg, const std::function<double(double, double)>& f);

// A surface over a control grid of z = f(x, y) at the nodes, origin (0, 0).
terrain::BSplineSurface SurfaceOf(int nx, int ny, double spacing,
                                  const std::function<double(double, double)>& f);

struct RunResult {
  int exitCode = -1;
  std::string out;
  std::string err;
};
// Runs the penrelief binary with arguments, from the source folder, stdin
// from /dev/null; with `timeoutS` > 0 a run that takes longer is killed (SIGALRM).
RunResult RunPenrelief(const std::vector<std::string>& args, double timeoutS = 0);

bool FileExists(const std::string& path);

}  // namespace penrelief::test
