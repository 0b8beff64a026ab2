#include "render/scene/view_placement.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "core/error.h"
#include "render/terrain/geometry.h"

namespace penrelief::scene {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

std::string Pair(glm::dvec2 p) {
  char buf[80];
  std::snprintf(buf, sizeof buf, "[%.10g, %.10g]", p.x, p.y);
  return buf;
}

// The exaggerated ground at a CRS point; a data Error naming `key` off the DEM or over a void.
double GroundAt(const terrain::Dem& dem, glm::dvec2 crs, double ve, const std::string& key) {
  std::optional<double> z = dem.ElevationAt(crs);
  if (!z)
    ThrowData(dem.info().path + ": " + key + " lies at " + Pair(crs) + " in " + dem.info().crsName +
              ", where the DEM has no data (outside it or over a void)");
  return *z * ve;
}

}  // namespace

terrain::ViewParams ResolveView(const terrain::ViewParams& view, const ViewPlacement& placement,
                                const terrain::Dem& dem) {
  terrain::ViewParams v = view;
  const terrain::DemInfo& info = dem.info();
  const double ve = v.verticalExaggeration;
  if (placement.lonLat) {
    glm::dvec2 e = terrain::LonLatToCrs(info, *placement.lonLat);
    v.eastingM = e.x;
    v.northingM = e.y;
  }
  const glm::dvec2 eye(v.eastingM, v.northingM);
  if (placement.heightAboveGroundM)
    v.elevationM = GroundAt(dem, eye, ve, "the viewpoint (view.height_above_ground_m)") +
                   *placement.heightAboveGroundM;
  if (placement.lookAt) {
    glm::dvec2 target = *placement.lookAt;
    bool lonLat = !terrain::PointInPolygon(info.footprint, target) && std::abs(target.x) <= 180.0 &&
                  std::abs(target.y) <= 90.0;
    if (lonLat) target = terrain::LonLatToCrs(info, target);
    double z = GroundAt(dem, target, ve, "view.look_at");
    glm::dvec2 d = target - eye;
    double run = glm::length(d);
    if (!(run > 0.0)) ThrowUsage("view.look_at is the viewpoint itself; give a point away from it");
    v.azimuthDeg = std::atan2(d.x, d.y) * kDegPerRad;
    if (v.azimuthDeg < 0) v.azimuthDeg += 360.0;
    v.altitudeDeg = std::atan2(z - v.elevationM, run) * kDegPerRad;
  }
  return v;
}

}  // namespace penrelief::scene
