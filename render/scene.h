// A scene file (TOML) parsed once into validated parameter structs. Unknown
// keys and out-of-range values are usage errors naming the key, file and line.
#pragma once

#include <string>

#include "render/camera.h"
#include "render/dem.h"
#include "render/terrain.h"
#include "render/tessellate.h"

namespace penrelief {

struct Scene {
  std::string path;  // the scene file
  DemSource dem;     // dem.path resolved against the scene's folder
  GridParams grid;
  ViewParams view;
  TessellationParams tessellation;
};

// Loads and validates a scene file.
Scene LoadScene(const std::string& path);

// Parses scene text; relative paths resolve against `folder`. For tests.
Scene ParseScene(const std::string& text, const std::string& name, const std::string& folder);

}  // namespace penrelief
