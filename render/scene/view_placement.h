// Viewpoints in the units people have (issue 13): longitude and latitude
// instead of easting and northing, a point to look at instead of an azimuth
// and altitude, a height above the ground instead of an elevation. The scene
// keeps what it was given; ResolveView turns it into plain ViewParams once the
// DEM (and with it the metric CRS and the ground) is known.
#pragma once

#include <optional>

#include <glm/glm.hpp>

#include "render/terrain/camera.h"
#include "render/terrain/dem.h"

namespace penrelief::scene {

struct ViewPlacement {
  std::optional<glm::dvec2> lonLat;          // view.lon, view.lat: WGS 84 degrees
  std::optional<glm::dvec2> lookAt;          // view.look_at: [lon, lat] or [easting, northing]
  std::optional<double> heightAboveGroundM;  // view.height_above_ground_m
};

// The view with the placement applied: the eye in the DEM's metric CRS, its
// elevation the exaggerated ground plus the height, and the azimuth and
// altitude towards the look-at point on the exaggerated ground. A look-at
// pair is taken as easting and northing when the DEM covers that point, else
// as longitude and latitude when it is in their range. Data Errors name the
// key when a point is off the DEM or over a void.
terrain::ViewParams ResolveView(const terrain::ViewParams& view, const ViewPlacement& placement,
                                const terrain::Dem& dem);

}  // namespace penrelief::scene
