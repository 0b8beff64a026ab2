// The default view of a whole DEM (issue 13): `penrelief render DEM` draws
// it and `penrelief scene DEM` writes it as a commented starter scene. The
// text is the one source: rendering the DEM parses the same text, so the
// scene written renders to the same drawing.
#pragma once

#include <optional>
#include <string>

#include "render/scene/scene.h"
#include "render/terrain/dem.h"

namespace penrelief::scene {

// The default view's fixed choices: from the south-east (looking north-west),
// 30 degrees down, Figure 13's exaggeration; hachures for the default
// machine's pen on its page, lit from the picture's upper left (issue 22).
inline constexpr double kStarterAzimuthDeg = 315.0;
inline constexpr double kStarterAltitudeDeg = -30.0;
inline constexpr double kStarterFovDeg = 25.0;
inline constexpr double kStarterExaggeration = 1.5;
inline constexpr double kStarterMargin = 0.04;  // of the image, on every side

// A starter scene (TOML) for the DEM at `demPath`: the whole DEM framed in a
// 640 x 400 px view from the south-east, 30 degrees down, on the default
// machine's page (the width of its paper inside the margins), drawn with
// hachures for its pen, at a control spacing near the DEM's own resolution,
// with comments on what to edit.
// `crs` is dem.crs for rasters without one. Errors as Dem::Open.
std::string StarterSceneText(const std::string& demPath, const std::optional<std::string>& crs);

// The starter scene, parsed (its path is the DEM's).
Scene StarterScene(const std::string& demPath, const std::optional<std::string>& crs);

// True when `path` names a scene file (.toml) rather than a DEM.
bool IsSceneFile(const std::string& path);

}  // namespace penrelief::scene
