#include "render/scene/scene.h"

#include <initializer_list>

#include "core/config.h"
#include "core/error.h"

namespace penrelief::scene {
namespace {

// [style] keys of the hachure method (render/lines/hachures.h).
void ParseHachureStyle(ConfigFile& cfg, lines::HachureParams& h) {
  h.method = cfg.Choice("style.method", "drainage", {"drainage", "hachures"}) == "hachures"
                 ? lines::DrawMethod::Hachures
                 : lines::DrawMethod::Drainage;
  std::string tone = cfg.Choice("style.tone", "spacing", {"spacing", "width", "both"});
  h.tone = tone == "spacing" ? lines::ToneMode::Spacing
           : tone == "width" ? lines::ToneMode::Width
                             : lines::ToneMode::Both;
  h.penWidthMm = cfg.Number("style.pen_width_mm", h.penWidthMm, Range::Closed(0.01, 20));
  h.minTone = cfg.Number("style.min_tone", h.minTone, Range::Closed(0.01, 1));
  h.minLengthMm = cfg.Number("style.hachure_min_length_mm", h.minLengthMm, Range::Closed(0, 1000));
  h.density = cfg.Number("style.hachure_density", h.density, Range::Closed(0.25, 4));
  h.testRatio = cfg.Number("style.hachure_test_ratio", h.testRatio, Range::Closed(0.1, 1));
  h.strokeLengthMm =
      cfg.Number("style.hachure_length_mm", h.strokeLengthMm, Range::Closed(0, 1000));
  lines::SkeletonParams& sk = h.skeleton;
  sk.enabled = cfg.Bool("style.skeleton", sk.enabled);
  sk.ridges = cfg.Bool("style.skeleton_ridges", sk.ridges);
  sk.minAreaM2 = cfg.Number("style.skeleton_min_area_m2", sk.minAreaM2, Range::Closed(1, 1e12));
  sk.samplesPerSpan = static_cast<int>(
      cfg.Integer("style.skeleton_samples_per_cell", sk.samplesPerSpan, Range::Closed(1, 8)));
  h.silhouettes = cfg.Choice("style.silhouettes", "contour", {"contour", "facets"}) == "facets"
                      ? lines::SilhouetteMode::Facets
                      : lines::SilhouetteMode::Contour;
}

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

void ParsePlacement(ConfigFile& cfg, Scene& s) {
  terrain::ViewParams& v = s.view;
  ViewPlacement& p = s.placement;
  DropReplacedWays(cfg, {"view.lon", "view.lat"}, {"view.easting_m", "view.northing_m"});
  DropReplacedWays(cfg, {"view.height_above_ground_m"}, {"view.elevation_m"});
  DropReplacedWays(cfg, {"view.look_at"}, {"view.azimuth_deg", "view.altitude_deg"});
  std::optional<double> lon = cfg.Number("view.lon", Range::Closed(-180, 180));
  std::optional<double> lat = cfg.Number("view.lat", Range::Closed(-90, 90));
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
    v.eastingM = cfg.RequiredNumber("view.easting_m", Range::Any());
    v.northingM = cfg.RequiredNumber("view.northing_m", Range::Any());
  }
  p.heightAboveGroundM = cfg.Number("view.height_above_ground_m", Range{0, 1e6, true, false});
  if (p.heightAboveGroundM) {
    if (cfg.Has("view.elevation_m"))
      cfg.Fail("view.elevation_m",
               "conflicts with view.height_above_ground_m; give one or the other");
  } else {
    if (!cfg.Has("view.elevation_m"))
      ThrowUsage(cfg.path() +
                 ": missing required key view.elevation_m (or view.height_above_ground_m)");
    v.elevationM = cfg.RequiredNumber("view.elevation_m", Range::Closed(-1e5, 1e6));
  }
  if (auto a = cfg.NumberArray("view.look_at", 2)) {
    for (const char* key : {"view.azimuth_deg", "view.altitude_deg"})
      if (cfg.Has(key)) cfg.Fail(key, "conflicts with view.look_at, which sets it");
    p.lookAt = glm::dvec2((*a)[0], (*a)[1]);
  }
}

Scene FromConfig(ConfigFile& cfg) {
  Scene s;
  s.path = cfg.path();

  // [dem]
  std::optional<std::string> demPath = cfg.Path("dem.path");
  if (!demPath) ThrowUsage(cfg.path() + ": missing required key dem.path");
  s.dem.path = *demPath;
  if (auto epsg = cfg.Integer("dem.epsg", Range::Closed(1024, 999999)))
    s.dem.epsg = static_cast<int>(*epsg);
  s.dem.cellSizeM = cfg.Number("dem.cell_size_m", Range::Above(0));
  if (auto o = cfg.NumberArray("dem.origin_m", 2)) s.dem.originM = glm::dvec2((*o)[0], (*o)[1]);
  s.dem.crs = cfg.String("dem.crs");
  s.dem.noData = cfg.Number("dem.nodata");
  s.dem.verticalUnit = cfg.String("dem.vertical_unit");
  if (s.dem.verticalUnit && !terrain::MetresPerVerticalUnit(*s.dem.verticalUnit))
    cfg.Fail("dem.vertical_unit",
             "is not a unit penrelief knows (m, ft, US survey foot, cm, mm, km)");
  s.dem.dropSpikes = cfg.Bool("dem.drop_spikes", false);

  // [grid]
  s.grid.spacingM = cfg.Number("grid.spacing_m", 50.0, Range::Closed(0.01, 1e5));
  s.grid.marginCells =
      static_cast<int>(cfg.Integer("grid.margin_cells", 4, Range::Closed(0, 1000)));
  s.grid.maxVoidFraction = cfg.Number("grid.max_void_fraction", 0.5, Range::Closed(0, 1));
  s.grid.maxNodes =
      static_cast<int>(cfg.Integer("grid.max_nodes", 4'000'000, Range::Closed(16, 64'000'000)));
  if (auto e = cfg.NumberArray("grid.extent", 4)) {
    const std::vector<double>& v = *e;
    if (!(v[0] < v[2] && v[1] < v[3]))
      cfg.Fail("grid.extent", "must be [xmin, ymin, xmax, ymax] with xmin < xmax and ymin < ymax");
    s.grid.extentCrs = terrain::Box2{{v[0], v[1]}, {v[2], v[3]}};
  }

  // [view]
  terrain::ViewParams& v = s.view;
  ParsePlacement(cfg, s);
  v.azimuthDeg = cfg.Number("view.azimuth_deg", 0.0, Range::Closed(-360, 360));
  v.altitudeDeg = cfg.Number("view.altitude_deg", 0.0, Range::Closed(-90, 90));
  v.fovDeg = cfg.Number("view.fov_deg", 18.0, Range::Open(0, 180));
  v.verticalExaggeration =
      cfg.Number("view.vertical_exaggeration", 1.0, Range{0, 100, true, false});
  v.widthPx = static_cast<int>(cfg.Integer("view.width_px", 1600, Range::Closed(1, 20000)));
  v.heightPx = static_cast<int>(cfg.Integer("view.height_px", 1000, Range::Closed(1, 20000)));
  v.nearM = cfg.Number("view.near_m", 1.0, Range{0, 1e6, true, false});
  std::optional<double> pw = cfg.Number("view.page_width_mm", Range{0, 1e5, true, false});
  std::optional<double> ph = cfg.Number("view.page_height_mm", Range{0, 1e5, true, false});
  if (pw.has_value() != ph.has_value())
    cfg.Fail(pw ? "view.page_width_mm" : "view.page_height_mm",
             "needs its partner: give both view.page_width_mm and view.page_height_mm");
  v.pageWidthMm = pw.value_or(0.0);
  v.pageHeightMm = ph.value_or(0.0);
  v.orthographic = cfg.Choice("view.projection", "perspective", {"perspective", "orthographic"}) ==
                   "orthographic";
  v.mapScale = cfg.Number("view.scale", v.mapScale, Range::Closed(1, 1e8));
  if (v.orthographic && !pw) {  // the page stays put when the pixels change
    v.pageWidthMm = v.widthPx * terrain::kMmPerPt;
    v.pageHeightMm = v.heightPx * terrain::kMmPerPt;
  }

  // [tessellation]
  mesh::TessellationParams& t = s.tessellation;
  std::optional<double> fpp =
      cfg.Number("tessellation.facets_per_pixel", Range{0, 64, true, false});
  t.facetsPerPixel = fpp.value_or(1.0);
  s.facetsPerPixelGiven = fpp.has_value();
  t.maxErrorPx = cfg.Number("tessellation.max_error_px", 0.5, Range{0, 1000, true, false});
  t.maxEdgePx = cfg.Number("tessellation.max_edge_px", 0.0, Range::Closed(0, 1e4));
  t.maxSubdivisions =
      static_cast<int>(cfg.Integer("tessellation.max_subdivisions", 512, Range::Closed(1, 4096)));
  std::string topo = cfg.Choice("tessellation.topology", "grid", {"grid", "delaunay"});
  t.topology = topo == "grid" ? mesh::Topology::Grid : mesh::Topology::Delaunay;
  t.jitter = cfg.Number("tessellation.jitter", t.jitter, Range::Closed(0, 0.45));
  t.occlusionCulling = cfg.Bool("tessellation.occlusion_culling", t.occlusionCulling);

  // [style]: Table 1 of the paper and the thresholds of the method.
  lines::StyleParams& st = s.style;
  st.lightAzimuthDeg =
      cfg.Number("style.light_azimuth_deg", st.lightAzimuthDeg, Range::Closed(-360, 360));
  st.lightAltitudeDeg =
      cfg.Number("style.light_altitude_deg", st.lightAltitudeDeg, Range::Closed(0, 90));
  st.maxWidthPt = cfg.Number("style.max_width_pt", st.maxWidthPt, Range{0, 100, true, false});
  st.slopeWeight = cfg.Number("style.slope_weight", st.slopeWeight, Range::Closed(0, 1));
  st.minWidthPt = cfg.Number("style.min_width_pt", st.minWidthPt, Range::Closed(0, 100));
  st.silhouetteWidthPt =
      cfg.Number("style.silhouette_width_pt", st.silhouetteWidthPt, Range{0, 100, true, false});
  st.minSlope = cfg.Number("style.min_slope", st.minSlope, Range::Closed(0, 1));
  ParseHachureStyle(cfg, s.hachures);

  // [mask]
  s.mask.supersample =
      static_cast<int>(cfg.Integer("mask.supersample", s.mask.supersample, Range::Closed(1, 8)));
  s.mask.depthTolerance =
      cfg.Number("mask.depth_tolerance", s.mask.depthTolerance, Range::Closed(0, 0.5));

  // [output]
  s.svgWidthStepPt =
      cfg.Number("output.svg_width_step_pt", s.svgWidthStepPt, Range::Closed(0.01, 10));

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
