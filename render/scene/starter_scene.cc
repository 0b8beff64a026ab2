#include "render/scene/starter_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "core/error.h"
#include "render/scene/scene_keys.h"
#include "render/terrain/camera.h"

namespace penrelief::scene {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
constexpr int kWidthPx = 1600, kHeightPx = 1000;
// Control nodes for a whole-DEM view: about this many at most.
constexpr double kStarterNodes = 1.5e6;

std::string Fixed2(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// A spacing with two significant digits, at least `v`.
double NiceSpacing(double v) {
  double p = std::pow(10.0, std::floor(std::log10(v)) - 1);
  return std::ceil(v / p - 1e-9) * p;
}

// True when every point projects inside the image, `margin` of it from each side.
bool Frames(const terrain::ViewParams& view, const std::vector<glm::dvec3>& points) {
  terrain::Camera cam(view, {0.0, 0.0});  // points are in the same frame as the eye
  const double mx = kStarterMargin * view.widthPx, my = kStarterMargin * view.heightPx;
  for (const glm::dvec3& p : points) {
    terrain::ScreenPoint sp = cam.Project(p);
    if (!(sp.depth > view.nearM)) return false;
    if (sp.px.x < mx || sp.px.x > view.widthPx - mx || sp.px.y < my || sp.px.y > view.heightPx - my)
      return false;
  }
  return true;
}

// The eye on the ray back from the DEM's centre that just frames the whole DEM.
terrain::ViewParams FrameWholeDem(const terrain::DemInfo& info) {
  terrain::ViewParams v;
  v.azimuthDeg = kStarterAzimuthDeg;
  v.altitudeDeg = kStarterAltitudeDeg;
  v.fovDeg = kStarterFovDeg;
  v.verticalExaggeration = kStarterExaggeration;
  v.widthPx = kWidthPx;
  v.heightPx = kHeightPx;
  const double ve = v.verticalExaggeration;
  glm::dvec2 c = 0.5 * (info.footprintBox.min + info.footprintBox.max);
  glm::dvec3 target(c, 0.5 * (info.zMinM + info.zMaxM) * ve);
  const double az = v.azimuthDeg * kRadPerDeg, alt = v.altitudeDeg * kRadPerDeg;
  glm::dvec3 dir(std::sin(az) * std::cos(alt), std::cos(az) * std::cos(alt), std::sin(alt));
  // Points relative to the target, so the camera frame stays near the origin.
  std::vector<glm::dvec3> points;
  for (const glm::dvec2& p : info.footprint)
    for (double z : {info.zMinM * ve, info.zMaxM * ve})
      points.push_back(glm::dvec3(p - c, z - target.z));
  auto at = [&](double d) {
    terrain::ViewParams w = v;
    glm::dvec3 eye = -d * dir;
    w.eastingM = eye.x;
    w.northingM = eye.y;
    w.elevationM = eye.z;
    return w;
  };
  glm::dvec2 size = info.footprintBox.max - info.footprintBox.min;
  double hi = std::max({size.x, size.y, 1.0});
  for (int it = 0; !Frames(at(hi), points); ++it) {
    if (it == 60) ThrowData(info.path + ": cannot frame the DEM in a default view");
    hi *= 2;
  }
  double lo = 0.0;
  for (int it = 0; it < 60; ++it) {
    double mid = 0.5 * (lo + hi);
    (Frames(at(mid), points) ? hi : lo) = mid;
  }
  terrain::ViewParams w = at(hi);
  w.eastingM += target.x;
  w.northingM += target.y;
  w.elevationM += target.z;
  return w;
}

}  // namespace

bool IsSceneFile(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext == ".toml";
}

std::string StarterSceneText(const std::string& demPath, const std::optional<std::string>& crs) {
  terrain::DemSource source;
  source.path = demPath;
  source.crs = crs;
  terrain::Dem dem = terrain::Dem::Open(source);
  const terrain::DemInfo& info = dem.info();
  terrain::ViewParams v = FrameWholeDem(info);
  glm::dvec2 size = info.footprintBox.max - info.footprintBox.min;
  double spacing =
      NiceSpacing(std::max(info.resolutionM, std::sqrt(size.x * size.y / kStarterNodes)));
  std::string abs = std::filesystem::absolute(demPath).lexically_normal().string();
  auto line = [](const char* key, const std::string& value) {
    return KeyLine(SceneKeyNamed(key), value);
  };
  auto example = [](const char* key, const std::string& value) {
    return KeyLine(SceneKeyNamed(key), value, true);
  };
  std::string t;
  t += "# A starter scene for " + demPath + ", written by `penrelief scene`.\n";
  t += "# The whole DEM seen from the south-east, 30 degrees down, framed in " +
       std::to_string(kWidthPx) + " x " + std::to_string(kHeightPx) +
       " px,\n# in the style of the paper's Figure 13. Edit it, then draw it with\n"
       "#   penrelief render THIS.toml -o out.svg --png out.png\n"
       "# Every key is listed by `penrelief scene --keys`.\n\n";
  t += "[dem]\n" + line("dem.path", TomlString(abs));
  t += "# Works in " + info.crsName + "; vertical unit " + info.verticalUnit + " (" +
       info.verticalUnitSource + ").\n";
  t += crs ? line("dem.crs", TomlString(*crs)) : example("dem.crs", "\"EPSG:4326\"");
  t += example("dem.nodata", "0") + example("dem.vertical_unit", "\"ft\"") +
       example("dem.drop_spikes", "true") + "\n";
  t += "[grid]\n# The DEM's resolution is " + Fixed2(info.resolutionM) + " m.\n";
  t += line("grid.spacing_m", Fixed2(spacing));
  t += example("grid.extent", "[xmin, ymin, xmax, ymax]") + "\n";
  t += "[view]\n";
  t += line("view.easting_m", Fixed2(v.eastingM)) + line("view.northing_m", Fixed2(v.northingM)) +
       line("view.elevation_m", Fixed2(v.elevationM));
  t += example("view.look_at", "[lon, lat]");
  t += line("view.azimuth_deg", Fixed2(v.azimuthDeg)) +
       line("view.altitude_deg", Fixed2(v.altitudeDeg)) + line("view.fov_deg", Fixed2(v.fovDeg)) +
       line("view.vertical_exaggeration", Fixed2(v.verticalExaggeration)) +
       line("view.width_px", std::to_string(v.widthPx)) +
       line("view.height_px", std::to_string(v.heightPx)) + "\n";
  t += "[tessellation]\n# The paper's 1.0 packs form lines a pixel apart: solid ink here.\n" +
       line("tessellation.facets_per_pixel", "0.5") + "\n";
  t += "[style]\n# Figure 13's light and slope weight (Table 1); lines for the whole-DEM size\n"
       "# (the paper's 3 pt merge into blotches at this scale).\n";
  t += line("style.light_azimuth_deg", "250.0") + line("style.light_altitude_deg", "45.0") +
       line("style.max_width_pt", "1.0") + line("style.min_width_pt", "0.25") +
       line("style.silhouette_width_pt", "1.2") + line("style.slope_weight", "0.4");
  return t;
}

Scene StarterScene(const std::string& demPath, const std::optional<std::string>& crs) {
  return ParseScene(StarterSceneText(demPath, crs), demPath);
}

}  // namespace penrelief::scene
