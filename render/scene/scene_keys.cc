#include "render/scene/scene_keys.h"

#include <charconv>
#include <stdexcept>
#include <utility>

#include "core/error.h"
#include "core/format.h"
#include "render/terrain/vertical_units.h"

namespace penrelief::scene {
namespace {

template <class T>
using Field = T& (*)(Scene&);

// A field read through its accessor from a scene that is only read.
template <class T>
const T& Get(Field<T> f, const Scene& s) {
  return f(const_cast<Scene&>(s));
}

SceneKey Num(std::string name, Range range, Field<double> f, std::string doc) {
  SceneKey k{std::move(name), KeyKind::Number, range, {}, 0, std::move(doc), {}, {}, {}};
  k.read = [f](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    f(s) = cfg.Number(key.name, f(s), key.range);
  };
  k.show = [f](const Scene& s) { return TomlNumber(Get(f, s)); };
  return k;
}

SceneKey Int(std::string name, Range range, Field<int> f, std::string doc) {
  SceneKey k{std::move(name), KeyKind::Integer, range, {}, 0, std::move(doc), {}, {}, {}};
  k.read = [f](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    f(s) = static_cast<int>(cfg.Integer(key.name, f(s), key.range));
  };
  k.show = [f](const Scene& s) { return std::to_string(Get(f, s)); };
  return k;
}

SceneKey Flag(std::string name, Field<bool> f, std::string doc) {
  SceneKey k{std::move(name), KeyKind::Bool, {}, {}, 0, std::move(doc), {}, {}, {}};
  k.read = [f](ConfigFile& cfg, const SceneKey& key, Scene& s) { f(s) = cfg.Bool(key.name, f(s)); };
  k.show = [f](const Scene& s) { return std::string(Get(f, s) ? "true" : "false"); };
  return k;
}

// A choice of words, each naming one value of the field.
template <class E>
SceneKey Pick(std::string name, std::vector<std::pair<std::string, E>> values, Field<E> f,
              std::string doc) {
  std::vector<std::string> words;
  for (const auto& [w, e] : values) words.push_back(w);
  SceneKey k{std::move(name), KeyKind::Choice, {}, words, 0, std::move(doc), {}, {}, {}};
  auto wordOf = [values](E e) {
    for (const auto& [w, v] : values)
      if (v == e) return w;
    return values.front().first;
  };
  k.read = [f, values, wordOf](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    const std::string w = cfg.Choice(key.name, wordOf(f(s)), key.choices);
    for (const auto& [word, v] : values)
      if (word == w) f(s) = v;
  };
  k.show = [f, wordOf](const Scene& s) { return TomlString(wordOf(Get(f, s))); };
  return k;
}

// A key that has no default value: absent means "not given".
SceneKey Optional(std::string name, KeyKind kind, std::string doc, std::string defaultNote,
                  Range range = Range::Any(), size_t count = 0) {
  return {std::move(name), kind, range, {}, count, std::move(doc), std::move(defaultNote), {}, {}};
}

// Keys the LoadScene code reads together (placement, the page): listed here
// for the reference, read there.
SceneKey ReadElsewhere(SceneKey k) {
  k.read = nullptr;
  return k;
}

std::string OptionalNumber(const std::optional<double>& v) {
  return v ? TomlNumber(*v) : "";
}

std::vector<SceneKey> DemKeys() {
  std::vector<SceneKey> keys;
  SceneKey path =
      Optional("dem.path", KeyKind::Path,
               "the DEM, relative to the file that names it; any raster GDAL reads", "required");
  path.read = [](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    std::optional<std::string> p = cfg.Path(key.name);
    if (!p) ThrowUsage(cfg.path() + ": missing required key " + key.name);
    s.dem.path = *p;
  };
  path.show = [](const Scene& s) { return s.dem.path.empty() ? "" : TomlString(s.dem.path); };
  keys.push_back(path);

  SceneKey epsg = Optional("dem.epsg", KeyKind::Integer,
                           "metric CRS to work in (EPSG code); default: the DEM's own if "
                           "projected in metres, else the UTM zone (WGS 84) of its centre",
                           "the DEM's own", Range::Closed(1024, 999999));
  epsg.read = [](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    if (auto e = cfg.Integer(key.name, key.range)) s.dem.epsg = static_cast<int>(*e);
  };
  epsg.show = [](const Scene& s) { return s.dem.epsg ? std::to_string(*s.dem.epsg) : ""; };
  keys.push_back(epsg);

  SceneKey cell = Optional("dem.cell_size_m", KeyKind::Number,
                           "rasters without a CRS only: the pixel size in metres",
                           "the raster's own", Range::Above(0));
  cell.read = [](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    s.dem.cellSizeM = cfg.Number(key.name, key.range);
  };
  cell.show = [](const Scene& s) { return OptionalNumber(s.dem.cellSizeM); };
  keys.push_back(cell);

  SceneKey origin = Optional("dem.origin_m", KeyKind::NumberArray,
                             "rasters without a CRS only: [x, y] of the upper-left corner in "
                             "metres",
                             "the raster's own", Range::Any(), 2);
  origin.read = [](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    if (auto o = cfg.NumberArray(key.name, key.count)) s.dem.originM = glm::dvec2((*o)[0], (*o)[1]);
  };
  origin.show = [](const Scene& s) {
    if (!s.dem.originM) return std::string();
    return "[" + TomlNumber(s.dem.originM->x) + ", " + TomlNumber(s.dem.originM->y) + "]";
  };
  keys.push_back(origin);

  return keys;
}

// What the DEM file says of itself, overridden.
std::vector<SceneKey> DemOverrideKeys() {
  std::vector<SceneKey> keys;
  SceneKey crs = Optional("dem.crs", KeyKind::String,
                          "the raster's CRS, any GDAL accepts (\"EPSG:4326\" for a lon/lat grid "
                          "without a .prj)",
                          "the file's own");
  crs.read = [](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    s.dem.crs = cfg.String(key.name);
  };
  crs.show = [](const Scene& s) { return s.dem.crs ? TomlString(*s.dem.crs) : ""; };
  keys.push_back(crs);

  SceneKey nodata = Optional("dem.nodata", KeyKind::Number,
                             "overrides the file's nodata value (a warning names it for a "
                             "constant 0 or minimum border strip)",
                             "the file's own");
  nodata.read = [](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    s.dem.noData = cfg.Number(key.name);
  };
  nodata.show = [](const Scene& s) { return OptionalNumber(s.dem.noData); };
  keys.push_back(nodata);

  SceneKey unit = Optional("dem.vertical_unit", KeyKind::String,
                           "the elevations' unit (m, ft, US survey foot, cm, mm, km) when the "
                           "file does not say or says wrongly",
                           "the file's own");
  unit.read = [](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    s.dem.verticalUnit = cfg.String(key.name);
    if (s.dem.verticalUnit && !terrain::MetresPerVerticalUnit(*s.dem.verticalUnit))
      cfg.Fail(key.name, "is not a unit penrelief knows (m, ft, US survey foot, cm, mm, km)");
  };
  unit.show = [](const Scene& s) {
    return s.dem.verticalUnit ? TomlString(*s.dem.verticalUnit) : "";
  };
  keys.push_back(unit);

  keys.push_back(Flag(
      "dem.drop_spikes", [](Scene& s) -> bool& { return s.dem.dropSpikes; },
      "cells more than 10 interquartile ranges beyond the quartiles (always warned of, by cell) "
      "become voids"));
  return keys;
}

std::vector<SceneKey> GridKeys() {
  std::vector<SceneKey> keys;
  keys.push_back(Num(
      "grid.spacing_m", Range::Closed(0.01, 1e5),
      [](Scene& s) -> double& { return s.grid.spacingM; },
      "control grid spacing in metres (the paper resampled a 10 m DEM to 50 m); with "
      "grid.levels > 1 the finest allowed"));
  keys.push_back(Int(
      "grid.levels", Range::Closed(1, 16), [](Scene& s) -> int& { return s.grid.levels; },
      "spacings grid.spacing_m times 1, 2, 4, ...: coarser with distance from the eye; 1 is "
      "one uniform spacing"));
  keys.push_back(Num(
      "grid.node_px", Range::Closed(0.25, 64), [](Scene& s) -> double& { return s.grid.nodePx; },
      "with grid.levels > 1, a node spacing spans about this many pixels where the view is "
      "nearest it, within a factor of 1.41 either way where grid.spacing_m and grid.levels "
      "allow (more when the nodes would exceed grid.max_nodes)"));
  SceneKey extent = Optional("grid.extent", KeyKind::NumberArray,
                             "[xmin, ymin, xmax, ymax] in CRS metres: crop the model to it",
                             "what the view can see", Range::Any(), 4);
  extent.read = [](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    if (auto e = cfg.NumberArray(key.name, key.count)) {
      const std::vector<double>& v = *e;
      if (!(v[0] < v[2] && v[1] < v[3]))
        cfg.Fail(key.name, "must be [xmin, ymin, xmax, ymax] with xmin < xmax and ymin < ymax");
      s.grid.extentCrs = terrain::Box2{{v[0], v[1]}, {v[2], v[3]}};
    }
  };
  extent.show = [](const Scene& s) {
    if (!s.grid.extentCrs) return std::string();
    const terrain::Box2& b = *s.grid.extentCrs;
    return "[" + TomlNumber(b.min.x) + ", " + TomlNumber(b.min.y) + ", " + TomlNumber(b.max.x) +
           ", " + TomlNumber(b.max.y) + "]";
  };
  keys.push_back(extent);
  keys.push_back(Int(
      "grid.margin_cells", Range::Closed(0, 1000),
      [](Scene& s) -> int& { return s.grid.marginCells; },
      "grid cells added around what the view can see"));
  keys.push_back(Num(
      "grid.max_void_fraction", Range::Closed(0, 1),
      [](Scene& s) -> double& { return s.grid.maxVoidFraction; },
      "a view whose visible area is more void than this is refused (a wrong nodata; the area "
      "outside a region's border counts too)"));
  keys.push_back(Int(
      "grid.max_nodes", Range::Closed(16, 64'000'000),
      [](Scene& s) -> int& { return s.grid.maxNodes; },
      "the control grid's node budget: a view that needs more is drawn at a coarser spacing, "
      "with a warning"));
  return keys;
}

std::vector<SceneKey> ViewKeys() {
  std::vector<SceneKey> keys;
  // The viewpoint is required, one way or the other (LoadScene reads them together).
  auto placement = [](SceneKey k) {
    k.read = nullptr;
    k.defaultNote = "required (or the other way)";
    return k;
  };
  keys.push_back(placement(Num(
      "view.easting_m", Range::Any(), [](Scene& s) -> double& { return s.view.eastingM; },
      "the viewpoint's easting in the CRS (or view.lon and view.lat)")));
  keys.push_back(placement(Num(
      "view.northing_m", Range::Any(), [](Scene& s) -> double& { return s.view.northingM; },
      "the viewpoint's northing in the CRS")));
  keys.push_back(placement(Num(
      "view.elevation_m", Range::Closed(-1e5, 1e7),
      [](Scene& s) -> double& { return s.view.elevationM; },
      "the viewpoint's height in the exaggerated frame, as the paper states it (or "
      "view.height_above_ground_m)")));
  keys.push_back(ReadElsewhere(Optional("view.lon", KeyKind::Number,
                                        "the viewpoint's longitude in WGS 84 degrees, instead of "
                                        "view.easting_m (with view.lat)",
                                        "", Range::Closed(-180, 180))));
  keys.push_back(ReadElsewhere(Optional("view.lat", KeyKind::Number,
                                        "the viewpoint's latitude in WGS 84 degrees, instead of "
                                        "view.northing_m (with view.lon)",
                                        "", Range::Closed(-90, 90))));
  keys.push_back(ReadElsewhere(
      Optional("view.height_above_ground_m", KeyKind::Number,
               "the viewpoint above the (exaggerated) ground, instead of view.elevation_m", "",
               Range{0, 1e6, true, false})));
  keys.push_back(ReadElsewhere(Optional(
      "view.look_at", KeyKind::NumberArray,
      "[lon, lat] or [easting, northing]: sets the azimuth and altitude towards that ground point",
      "", Range::Any(), 2)));
  keys.push_back(Num(
      "view.azimuth_deg", Range::Closed(-360, 360),
      [](Scene& s) -> double& { return s.view.azimuthDeg; },
      "view direction, clockwise from north"));
  keys.push_back(Num(
      "view.altitude_deg", Range::Closed(-90, 90),
      [](Scene& s) -> double& { return s.view.altitudeDeg; },
      "view direction above the horizontal, -90 (straight down) to 90"));
  keys.push_back(Num(
      "view.fov_deg", Range::Open(0, 180), [](Scene& s) -> double& { return s.view.fovDeg; },
      "horizontal field of view in degrees"));
  keys.push_back(Num(
      "view.vertical_exaggeration", Range{0, 100, true, false},
      [](Scene& s) -> double& { return s.view.verticalExaggeration; }, "multiplies elevations"));
  keys.push_back(Int(
      "view.width_px", Range::Closed(1, 20000), [](Scene& s) -> int& { return s.view.widthPx; },
      "image width in pixels"));
  keys.push_back(Int(
      "view.height_px", Range::Closed(1, 20000), [](Scene& s) -> int& { return s.view.heightPx; },
      "image height in pixels"));
  keys.push_back(Num(
      "view.near_m", Range{0, 1e6, true, false}, [](Scene& s) -> double& { return s.view.nearM; },
      "near clipping distance in metres"));
  for (const char* side : {"width", "height"}) {
    SceneKey k = ReadElsewhere(Optional(std::string("view.page_") + side + "_mm", KeyKind::Number,
                                        std::string("the page's ") + side +
                                            " in mm the image is fitted to, centred (with its "
                                            "partner)",
                                        "one point per pixel", Range{0, 1e5, true, false}));
    const bool width = side[0] == 'w';
    k.show = [width](const Scene& s) {
      const double v = width ? s.view.pageWidthMm : s.view.pageHeightMm;
      return s.view.pageWidthMm > 0 && s.view.pageHeightMm > 0 ? TomlNumber(v) : std::string();
    };
    keys.push_back(k);
  }
  keys.push_back(Pick<bool>(
      "view.projection", {{"perspective", false}, {"orthographic", true}},
      [](Scene& s) -> bool& { return s.view.orthographic; },
      "orthographic: parallel rays along the view direction (a map with view.altitude_deg = -90)"));
  keys.push_back(Num(
      "view.scale", Range::Closed(1, 1e8), [](Scene& s) -> double& { return s.view.mapScale; },
      "orthographic views: page mm = ground m x 1000 / scale"));
  return keys;
}

std::vector<SceneKey> TessellationKeys() {
  std::vector<SceneKey> keys;
  SceneKey fpp = Optional("tessellation.facets_per_pixel", KeyKind::Number,
                          "target facets per square pixel of front-facing surface (hachures "
                          "follow the pen when unset)",
                          "1 (hachures: the pen's)", Range{0, 64, true, false});
  fpp.read = [](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    std::optional<double> v = cfg.Number(key.name, key.range);
    s.tessellation.facetsPerPixel = v.value_or(s.tessellation.facetsPerPixel);
    s.facetsPerPixelGiven = v.has_value();
  };
  fpp.show = [](const Scene& s) { return TomlNumber(s.tessellation.facetsPerPixel); };
  keys.push_back(fpp);
  keys.push_back(Num(
      "tessellation.max_error_px", Range{0, 1000, true, false},
      [](Scene& s) -> double& { return s.tessellation.maxErrorPx; },
      "target screen deviation from the exact surface, in pixels"));
  SceneKey edge = Num(
      "tessellation.max_edge_px", Range::Closed(0, 1e4),
      [](Scene& s) -> double& { return s.tessellation.maxEdgePx; },
      "longest facet edge on screen in pixels; 0: 3 / sqrt(facets_per_pixel)");
  keys.push_back(edge);
  keys.push_back(Int(
      "tessellation.max_subdivisions", Range::Closed(1, 4096),
      [](Scene& s) -> int& { return s.tessellation.maxSubdivisions; },
      "subdivisions per patch side at most"));
  keys.push_back(Pick<mesh::Topology>(
      "tessellation.topology",
      {{"grid", mesh::Topology::Grid}, {"delaunay", mesh::Topology::Delaunay}},
      [](Scene& s) -> mesh::Topology& { return s.tessellation.topology; },
      "grid (the tessellation's own connectivity) or delaunay (the paper's CGAL choice)"));
  keys.push_back(Num(
      "tessellation.jitter", Range::Closed(0, 0.45),
      [](Scene& s) -> double& { return s.tessellation.jitter; },
      "samples move up to this share of a step, so drainage does not snap to grid "
      "directions"));
  keys.push_back(Flag(
      "tessellation.occlusion_culling",
      [](Scene& s) -> bool& { return s.tessellation.occlusionCulling; },
      "patches hidden behind nearer terrain keep only the error bound"));
  return keys;
}

// [style]: Table 1 of the paper and the thresholds of its method.
std::vector<SceneKey> StyleKeys() {
  std::vector<SceneKey> keys;
  SceneKey light = Pick<lines::LightMode>(
      "style.light", {{"view", lines::LightMode::View}, {"fixed", lines::LightMode::Fixed}},
      [](Scene& s) -> lines::LightMode& { return s.style.light; },
      "view: from the picture's upper left wherever the camera looks (the cartographic "
      "convention); fixed: from light_azimuth_deg");
  light.defaultNote = "\"view\" (\"fixed\" where light_azimuth_deg is given)";
  keys.push_back(ReadElsewhere(light));
  SceneKey azimuth = Num(
      "style.light_azimuth_deg", Range::Closed(-360, 360),
      [](Scene& s) -> double& { return s.style.lightAzimuthDeg; },
      "the light's direction, clockwise from north (style.light = \"fixed\")");
  azimuth.defaultNote = "250.0 (Figure 13's), with style.light = \"fixed\"";
  azimuth.show = [](const Scene& s) {
    return s.style.light == lines::LightMode::View ? std::string()
                                                   : TomlNumber(s.style.lightAzimuthDeg);
  };
  keys.push_back(azimuth);
  keys.push_back(Num(
      "style.light_altitude_deg", Range::Closed(0, 90),
      [](Scene& s) -> double& { return s.style.lightAltitudeDeg; },
      "the light's height above the horizon (with style.light = \"view\": out of the "
      "picture, towards the eye)"));
  keys.push_back(Num(
      "style.max_width_pt", Range{0, 100, true, false},
      [](Scene& s) -> double& { return s.style.maxWidthPt; },
      "MW, the widest form line (the paper's equations 2-4)"));
  keys.push_back(Num(
      "style.slope_weight", Range::Closed(0, 1),
      [](Scene& s) -> double& { return s.style.slopeWeight; },
      "SW: weight of slope over shading in a line's width"));
  keys.push_back(Num(
      "style.min_width_pt", Range::Closed(0, 100),
      [](Scene& s) -> double& { return s.style.minWidthPt; }, "narrower form lines are not drawn"));
  keys.push_back(Num(
      "style.silhouette_width_pt", Range{0, 100, true, false},
      [](Scene& s) -> double& { return s.style.silhouetteWidthPt; }, "the silhouettes' width"));
  keys.push_back(Num(
      "style.min_slope", Range::Closed(0, 1), [](Scene& s) -> double& { return s.style.minSlope; },
      "rise over run below which a vertex is a flat and drains nowhere"));
  return keys;
}

// The method, and the keys of the hachure method (render/lines/hachures.h).
std::vector<SceneKey> HachureKeys() {
  std::vector<SceneKey> keys;
  keys.push_back(Pick<lines::DrawMethod>(
      "style.method",
      {{"drainage", lines::DrawMethod::Drainage}, {"hachures", lines::DrawMethod::Hachures}},
      [](Scene& s) -> lines::DrawMethod& { return s.hachures.method; },
      "drainage (the paper's form lines) or hachures (evenly spaced fall lines for the pen)"));
  keys.push_back(Pick<lines::ToneMode>(
      "style.tone",
      {{"spacing", lines::ToneMode::Spacing},
       {"width", lines::ToneMode::Width},
       {"both", lines::ToneMode::Both}},
      [](Scene& s) -> lines::ToneMode& { return s.hachures.tone; },
      "hachures: tone by spacing (lines one pen wide), width (lines MW apart) or both"));
  keys.push_back(Num(
      "style.pen_width_mm", Range::Closed(0.01, 20),
      [](Scene& s) -> double& { return s.hachures.penWidthMm; },
      "hachures: the pen's width (render --machine uses the machine's)"));
  keys.push_back(Num(
      "style.min_tone", Range::Closed(0.01, 1),
      [](Scene& s) -> double& { return s.hachures.minTone; },
      "hachures: paler than this W / MW stays paper"));
  SceneKey maxTone = Num(
      "style.max_tone", Range{0.01, 1, true, false},
      [](Scene& s) -> double& { return s.hachures.maxTone; },
      "hachures: the darkest tone, in (min_tone, 1]: W / MW is mapped into [min_tone, "
      "max_tone], so the darkest slope stays distinct lines");
  maxTone.read = [](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    s.hachures.maxTone =
        cfg.Number(key.name, s.hachures.maxTone, Range{s.hachures.minTone, 1, true, false});
  };
  keys.push_back(maxTone);
  keys.push_back(Num(
      "style.hachure_min_length_mm", Range::Closed(0, 1000),
      [](Scene& s) -> double& { return s.hachures.minLengthMm; },
      "hachures: shorter lines are dropped"));
  keys.push_back(Num(
      "style.hachure_density", Range::Closed(0.25, 4),
      [](Scene& s) -> double& { return s.hachures.density; },
      "hachures: d_sep = pen / (density x tone) (Jobard and Lefer: 1)"));
  keys.push_back(Num(
      "style.hachure_test_ratio", Range::Closed(0.1, 1),
      [](Scene& s) -> double& { return s.hachures.testRatio; },
      "hachures: d_test = ratio x d_sep (Jobard and Lefer: 0.5)"));
  keys.push_back(Num(
      "style.hachure_length_mm", Range::Closed(0, 1000),
      [](Scene& s) -> double& { return s.hachures.strokeLengthMm; },
      "hachures: cut lines into staggered strokes this long (gaps half as long); 0 "
      "keeps them whole"));
  keys.push_back(Pick<lines::SilhouetteMode>(
      "style.silhouettes",
      {{"contour", lines::SilhouetteMode::Contour}, {"facets", lines::SilhouetteMode::Facets}},
      [](Scene& s) -> lines::SilhouetteMode& { return s.hachures.silhouettes; },
      "hachures: the exact surface's contour generator, or facets for the mesh's facet edges"));
  keys.push_back(Flag(
      "style.skeleton", [](Scene& s) -> bool& { return s.hachures.skeleton.enabled; },
      "hachures: draw valley and ridge lines in a skeleton layer"));
  keys.push_back(Flag(
      "style.skeleton_ridges", [](Scene& s) -> bool& { return s.hachures.skeleton.ridges; },
      "ridge lines as well as valley lines"));
  keys.push_back(Num(
      "style.skeleton_min_area_m2", Range::Closed(1, 1e12),
      [](Scene& s) -> double& { return s.hachures.skeleton.minAreaM2; },
      "upstream ground area (m^2) where a skeletal line starts"));
  keys.push_back(Int(
      "style.skeleton_samples_per_cell", Range::Closed(1, 8),
      [](Scene& s) -> int& { return s.hachures.skeleton.samplesPerSpan; },
      "flow grid samples per control grid cell"));
  keys.push_back(Flag(
      "style.rivers", [](Scene& s) -> bool& { return s.hachures.rivers.enabled; },
      "hachures: draw the valley lines as rivers in a water layer, wider downstream (for a "
      "blue pen: [pens] water)"));
  keys.push_back(Num(
      "style.river_min_area_m2", Range::Closed(1, 1e12),
      [](Scene& s) -> double& { return s.hachures.rivers.minAreaM2; },
      "drained ground area (m^2) where a river starts, at the water pen's width"));
  keys.push_back(Num(
      "style.river_max_width_pt", Range{0, 100, true, false},
      [](Scene& s) -> double& { return s.hachures.rivers.maxWidthPt; }, "the widest river"));
  keys.push_back(Num(
      "style.river_width_exponent", Range::Closed(0, 2),
      [](Scene& s) -> double& { return s.hachures.rivers.exponent; },
      "river width grows as (drained area / river_min_area_m2) to this power (channels: 0.5)"));
  return keys;
}

// [pens]: each layer's pen, by its name in the machine profile.
SceneKey LayerPen(const std::string& layer) {
  SceneKey k = Optional("pens." + layer, KeyKind::String,
                        "the pen (a [[pens]] name of the machine) that draws the " + layer +
                            " layer, with render --machine",
                        "the machine's first pen");
  k.read = [layer](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    if (auto pen = cfg.String(key.name)) s.layerPens[layer] = *pen;
  };
  k.show = [layer](const Scene& s) {
    auto it = s.layerPens.find(layer);
    return it == s.layerPens.end() ? std::string() : TomlString(it->second);
  };
  return k;
}

std::vector<SceneKey> PenKeys() {
  std::vector<SceneKey> keys;
  for (int c = 0; c < lines::kStrokeClassCount; ++c)
    keys.push_back(LayerPen(lines::StrokeClassName(static_cast<lines::StrokeClass>(c))));
  SceneKey order =
      Optional("pens.order", KeyKind::StringArray,
               "the pens' drawing order by name; the rest follow light to dark", "light to dark");
  order.read = [](ConfigFile& cfg, const SceneKey& key, Scene& s) {
    if (auto names = cfg.StringArray(key.name)) s.penOrder = *names;
  };
  order.show = [](const Scene& s) {
    if (s.penOrder.empty()) return std::string();
    std::string t = "[";
    for (size_t i = 0; i < s.penOrder.size(); ++i) t += (i ? ", " : "") + TomlString(s.penOrder[i]);
    return t + "]";
  };
  keys.push_back(order);
  return keys;
}

std::vector<SceneKey> OutputKeys() {
  std::vector<SceneKey> keys;
  keys.push_back(Int(
      "mask.supersample", Range::Closed(1, 8), [](Scene& s) -> int& { return s.mask.supersample; },
      "depth mask samples per pixel side"));
  keys.push_back(Num(
      "mask.depth_tolerance", Range::Closed(0, 0.5),
      [](Scene& s) -> double& { return s.mask.depthTolerance; },
      "relative depth slack of the visibility test"));
  keys.push_back(Num(
      "output.svg_width_step_pt", Range::Closed(0.01, 10),
      [](Scene& s) -> double& { return s.svgWidthStepPt; },
      "SVG stroke widths are rounded to this step"));
  return keys;
}

std::vector<SceneKey> AllKeys() {
  std::vector<SceneKey> all;
  for (auto part : {DemKeys, DemOverrideKeys, GridKeys, ViewKeys, TessellationKeys, StyleKeys,
                    HachureKeys, OutputKeys, PenKeys}) {
    std::vector<SceneKey> keys = part();
    all.insert(all.end(), std::make_move_iterator(keys.begin()),
               std::make_move_iterator(keys.end()));
  }
  return all;
}

std::string Escaped(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

}  // namespace

const std::vector<SceneKey>& SceneKeys() {
  static const std::vector<SceneKey> keys = AllKeys();
  return keys;
}

const SceneKey& SceneKeyNamed(std::string_view name) {
  for (const SceneKey& k : SceneKeys())
    if (k.name == name) return k;
  throw std::logic_error("no scene key " + std::string(name));
}

std::string DefaultText(const SceneKey& key) {
  if (!key.defaultNote.empty()) return key.defaultNote;
  return key.show ? key.show(Scene{}) : std::string();
}

std::string Describe(const SceneKey& key) {
  switch (key.kind) {
    case KeyKind::Number:
      return "number " + key.range.Describe();
    case KeyKind::Integer:
      return "whole number " + key.range.Describe();
    case KeyKind::Bool:
      return "true or false";
    case KeyKind::String:
      return "string";
    case KeyKind::Path:
      return "file path";
    case KeyKind::Choice: {
      std::string s;
      for (size_t i = 0; i < key.choices.size(); ++i)
        s += (i ? (i + 1 == key.choices.size() ? " or " : ", ") : "") +
             ("\"" + key.choices[i] + "\"");
      return s;
    }
    case KeyKind::NumberArray:
      return (key.count ? std::to_string(key.count) + " numbers" : std::string("numbers"));
    case KeyKind::StringArray:
      return "strings";
  }
  return {};
}

std::string KeyLine(const SceneKey& key, const std::string& value, bool commented) {
  const std::string field = key.name.substr(key.name.find('.') + 1);
  return (commented ? "# " : "") + field + " = " + value + "   # " + key.doc + "\n";
}

std::string SceneKeysMarkdown() {
  std::string t = "| key | default | allowed | meaning |\n| --- | --- | --- | --- |\n";
  for (const SceneKey& k : SceneKeys()) {
    const std::string d = DefaultText(k);
    t += "| `" + k.name + "` | " + (d.empty() ? "" : Escaped(d)) + " | " + Escaped(Describe(k)) +
         " | " + Escaped(k.doc) + " |\n";
  }
  return t;
}

std::string TomlNumber(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // TOML floats need a point
  return s;
}

std::string TomlString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace penrelief::scene
