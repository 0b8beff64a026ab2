// A scene file (TOML) parsed once into validated parameter structs. Unknown
// keys and out-of-range values are usage errors naming the key, file and line.
#pragma once

#include <string>

#include "render/camera.h"
#include "render/dem.h"
#include "render/hachures.h"
#include "render/strokes.h"
#include "render/terrain.h"
#include "render/tessellate.h"
#include "render/view_placement.h"
#include "render/visibility.h"

namespace penrelief {

struct Scene {
  std::string path;  // the scene file
  DemSource dem;     // dem.path resolved against the scene's folder
  GridParams grid;
  ViewParams view;
  ViewPlacement placement;  // view.lon/lat, look_at, height_above_ground_m (ResolveView)
  TessellationParams tessellation;
  StyleParams style;
  HachureParams hachures;  // style.method, style.tone, style.pen_width_mm, style.hachure_*
  bool facetsPerPixelGiven =
      false;  // tessellation.facets_per_pixel set (else hachures follow the pen)
  MaskParams mask;
  double svgWidthStepPt = 0.25;  // output.svg_width_step_pt
};

// Loads and validates a scene file.
Scene LoadScene(const std::string& path);

// Parses scene text; relative paths resolve against the folder of `name`. For tests.
Scene ParseScene(const std::string& text, const std::string& name);

}  // namespace penrelief
