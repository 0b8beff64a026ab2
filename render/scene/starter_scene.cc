#include "render/scene/starter_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "render/terrain/camera.h"

namespace penrelief::scene {
namespace {

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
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
  std::string t;
  t += "# A starter scene for " + demPath + ", written by `penrelief scene`.\n";
  t += "# The whole DEM seen from the south-east, 30 degrees down, framed in " +
       std::to_string(kWidthPx) + " x " + std::to_string(kHeightPx) +
       " px,\n# in the style of the paper's Figure 13. Edit it, then draw it with\n"
       "#   penrelief render THIS.toml -o out.svg --png out.png\n\n";
  t += "[dem]\npath = \"" + abs + "\"\n";
  t += "# Works in " + info.crsName + "; vertical unit " + info.verticalUnit + " (" +
       info.verticalUnitSource + ").\n";
  if (crs) {
    t += "crs = \"" + *crs + "\"\n";
  } else {
    t += "# crs = \"EPSG:4326\"        # the CRS, for rasters that have none\n";
  }
  t += "# nodata = 0                 # overrides the file's nodata value\n"
       "# vertical_unit = \"ft\"       # when the file does not say (or says wrongly)\n"
       "# drop_spikes = true         # treat implausible cells as voids\n\n";
  t += "[grid]\n";
  t += "spacing_m = " + Fixed2(spacing) + "   # control net spacing; the DEM's resolution is " +
       Fixed2(info.resolutionM) + " m\n";
  t += "# extent = [xmin, ymin, xmax, ymax]   # crop, in the CRS's metres\n\n";
  t += "[view]\n";
  t += "easting_m = " + Fixed2(v.eastingM) + "\n";
  t += "northing_m = " + Fixed2(v.northingM) + "\n";
  t += "elevation_m = " + Fixed2(v.elevationM) + "   # in the exaggerated frame\n";
  t += "# Or: lon = ..., lat = ... (WGS 84 degrees); height_above_ground_m = ...;\n"
       "# look_at = [lon, lat] or [easting, northing] instead of the two angles below.\n";
  t += "azimuth_deg = " + Fixed2(v.azimuthDeg) + "   # clockwise from north\n";
  t += "altitude_deg = " + Fixed2(v.altitudeDeg) + "   # below the horizon is negative\n";
  t += "fov_deg = " + Fixed2(v.fovDeg) + "\n";
  t += "vertical_exaggeration = " + Fixed2(v.verticalExaggeration) + "\n";
  t += "width_px = " + std::to_string(v.widthPx) + "\n";
  t += "height_px = " + std::to_string(v.heightPx) + "\n\n";
  t += "[tessellation]\n"
       "facets_per_pixel = 0.5   # the paper's 1.0 packs form lines a pixel apart: solid ink "
       "here\n\n";
  t += "[style]   # Figure 13's light and slope weight (Table 1), lines for the whole-DEM size\n"
       "light_azimuth_deg = 250.0\n"
       "light_altitude_deg = 45.0\n"
       "max_width_pt = 1.0   # the paper's 3.0 merges into blotches at this scale\n"
       "min_width_pt = 0.25\n"
       "silhouette_width_pt = 1.2\n"
       "slope_weight = 0.4\n";
  return t;
}

Scene StarterScene(const std::string& demPath, const std::optional<std::string>& crs) {
  return ParseScene(StarterSceneText(demPath, crs), demPath);
}

}  // namespace penrelief::scene
