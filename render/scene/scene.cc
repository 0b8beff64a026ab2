#include "render/scene/scene.h"

#include <initializer_list>

#include "core/config.h"
#include "core/error.h"
#include "render/scene/scene_keys.h"

namespace penrelief::scene {
namespace {

// The viewpoint: easting and northing or view.lon and view.lat; an elevation
// or a height above the ground; and optionally a point to look at instead of
// an azimuth and altitude (resolved against the DEM by ResolveView).
// With `extends`, a nearer file that sets the viewpoint, the elevation or
// the direction one way replaces the base's other way of setting it, as it
// replaces any one key (a preview's saved easting over its base's view.lon).
void DropReplacedWays(ConfigFile& cfg, std::initializer_list<const char*> a,
                      std::initializer_list<const char*> b) {
  auto nearest = [&](std::initializer_list<const char*> keys) {
    int n = -1;
    for (const char* k : keys)
      if (int l = cfg.Layer(k); l >= 0 && (n < 0 || l < n)) n = l;
    return n;
  };
  const int la = nearest(a), lb = nearest(b);
  if (la < 0 || lb < 0 || la == lb) return;
  for (const char* k : la < lb ? b : a) cfg.Drop(k);
}

void DropReplacedPlacement(ConfigFile& cfg) {
  DropReplacedWays(cfg, {"view.lon", "view.lat"}, {"view.easting_m", "view.northing_m"});
  DropReplacedWays(cfg, {"view.height_above_ground_m"}, {"view.elevation_m"});
  DropReplacedWays(cfg, {"view.look_at"}, {"view.azimuth_deg", "view.altitude_deg"});
}

// The key's range, as the registry gives it.
Range RangeOf(const char* key) {
  return SceneKeyNamed(key).range;
}

void ParsePlacement(ConfigFile& cfg, Scene& s) {
  terrain::ViewParams& v = s.view;
  ViewPlacement& p = s.placement;
  std::optional<double> lon = cfg.Number("view.lon", RangeOf("view.lon"));
  std::optional<double> lat = cfg.Number("view.lat", RangeOf("view.lat"));
  if (lon.has_value() != lat.has_value())
    cfg.Fail(lon ? "view.lon" : "view.lat", "needs its partner: give both view.lon and view.lat");
  if (lon) {
    for (const char* key : {"view.easting_m", "view.northing_m"})
      if (cfg.Has(key))
        cfg.Fail(key, "conflicts with view.lon and view.lat; give one or the other");
    p.lonLat = glm::dvec2(*lon, *lat);
  } else {
    if (!cfg.Has("view.easting_m") && !cfg.Has("view.northing_m"))
      ThrowUsage(cfg.path() +
                 ": missing required key view.easting_m (or view.lon and view.lat for the "
                 "viewpoint in degrees)");
    v.eastingM = cfg.RequiredNumber("view.easting_m", RangeOf("view.easting_m"));
    v.northingM = cfg.RequiredNumber("view.northing_m", RangeOf("view.northing_m"));
  }
  p.heightAboveGroundM =
      cfg.Number("view.height_above_ground_m", RangeOf("view.height_above_ground_m"));
  if (p.heightAboveGroundM) {
    if (cfg.Has("view.elevation_m"))
      cfg.Fail("view.elevation_m",
               "conflicts with view.height_above_ground_m; give one or the other");
  } else {
    if (!cfg.Has("view.elevation_m"))
      ThrowUsage(cfg.path() +
                 ": missing required key view.elevation_m (or view.height_above_ground_m)");
    v.elevationM = cfg.RequiredNumber("view.elevation_m", RangeOf("view.elevation_m"));
  }
  if (auto a = cfg.NumberArray("view.look_at", 2)) {
    for (const char* key : {"view.azimuth_deg", "view.altitude_deg"})
      if (cfg.Has(key)) cfg.Fail(key, "conflicts with view.look_at, which sets it");
    p.lookAt = glm::dvec2((*a)[0], (*a)[1]);
  }
}

// The page the image is fitted to: both sides or neither; an orthographic
// view without one keeps one point per pixel, so the page stays put when the
// pixels change.
void ParsePage(ConfigFile& cfg, Scene& s) {
  terrain::ViewParams& v = s.view;
  std::optional<double> pw = cfg.Number("view.page_width_mm", RangeOf("view.page_width_mm"));
  std::optional<double> ph = cfg.Number("view.page_height_mm", RangeOf("view.page_height_mm"));
  if (pw.has_value() != ph.has_value())
    cfg.Fail(pw ? "view.page_width_mm" : "view.page_height_mm",
             "needs its partner: give both view.page_width_mm and view.page_height_mm");
  v.pageWidthMm = pw.value_or(0.0);
  v.pageHeightMm = ph.value_or(0.0);
  if (v.orthographic && !pw) {
    v.pageWidthMm = v.widthPx * terrain::kMmPerPt;
    v.pageHeightMm = v.heightPx * terrain::kMmPerPt;
  }
}

Scene FromConfig(ConfigFile& cfg) {
  Scene s;
  s.path = cfg.path();
  std::vector<std::string> names;
  for (const SceneKey& key : SceneKeys()) names.push_back(key.name);
  cfg.Declare(names);
  DropReplacedPlacement(cfg);
  for (const SceneKey& key : SceneKeys())
    if (key.read) key.read(cfg, key, s);
  ParsePlacement(cfg, s);
  ParsePage(cfg, s);
  cfg.RejectUnknownKeys();
  return s;
}

}  // namespace

Scene LoadScene(const std::string& path) {
  ConfigFile cfg = ConfigFile::Load(path);
  return FromConfig(cfg);
}

Scene ParseScene(const std::string& text, const std::string& name) {
  ConfigFile cfg = ConfigFile::Parse(text, name);
  return FromConfig(cfg);
}

}  // namespace penrelief::scene
