#include "render/scene/scene_toml.h"

#include <charconv>
#include <filesystem>

namespace penrelief::scene {
namespace {

std::string Num(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // TOML floats need a point
  return s;
}

std::string Quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string SceneToToml(const Scene& s, const std::string& extendsPath) {
  std::string t = "# Saved by penrelief preview; render reproduces this view and style.\n";
  t += "extends = " + Quoted(std::filesystem::absolute(extendsPath).lexically_normal().string()) +
       "\n\n[view]\n";
  const terrain::ViewParams& v = s.view;
  t += "easting_m = " + Num(v.eastingM) + "\n";
  t += "northing_m = " + Num(v.northingM) + "\n";
  t += "elevation_m = " + Num(v.elevationM) + "\n";
  t += "azimuth_deg = " + Num(v.azimuthDeg) + "\n";
  t += "altitude_deg = " + Num(v.altitudeDeg) + "\n";
  t += "fov_deg = " + Num(v.fovDeg) + "\n";
  t += "vertical_exaggeration = " + Num(v.verticalExaggeration) + "\n";
  t += "width_px = " + std::to_string(v.widthPx) + "\n";
  t += "height_px = " + std::to_string(v.heightPx) + "\n";
  t += "near_m = " + Num(v.nearM) + "\n";
  if (v.pageWidthMm > 0 && v.pageHeightMm > 0) {
    t += "page_width_mm = " + Num(v.pageWidthMm) + "\n";
    t += "page_height_mm = " + Num(v.pageHeightMm) + "\n";
  }
  t += "\n[tessellation]\nfacets_per_pixel = " + Num(s.tessellation.facetsPerPixel) + "\n";
  const lines::StyleParams& st = s.style;
  t += "\n[style]\n";
  t += "light_azimuth_deg = " + Num(st.lightAzimuthDeg) + "\n";
  t += "light_altitude_deg = " + Num(st.lightAltitudeDeg) + "\n";
  t += "max_width_pt = " + Num(st.maxWidthPt) + "\n";
  t += "slope_weight = " + Num(st.slopeWeight) + "\n";
  t += "min_width_pt = " + Num(st.minWidthPt) + "\n";
  t += "silhouette_width_pt = " + Num(st.silhouetteWidthPt) + "\n";
  t += "min_slope = " + Num(st.minSlope) + "\n";
  return t;
}

}  // namespace penrelief::scene
