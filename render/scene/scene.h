// A scene file (TOML) parsed once into validated parameter structs. Unknown
// keys and out-of-range values are usage errors naming the key, file and line.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "render/lines/hachures.h"
#include "render/lines/strokes.h"
#include "render/lines/visibility.h"
#include "render/mesh/tessellate.h"
#include "render/scene/view_placement.h"
#include "render/terrain/camera.h"
#include "render/terrain/dem.h"
#include "render/terrain/terrain.h"

namespace penrelief::scene {

struct Scene {
  std::string path;        // the scene file
  terrain::DemSource dem;  // dem.path resolved against the scene's folder
  terrain::GridParams grid;
  terrain::ViewParams view;
  ViewPlacement placement;  // view.lon/lat, look_at, height_above_ground_m (ResolveView)
  mesh::TessellationParams tessellation;
  lines::StyleParams style{.light = lines::LightMode::View};  // a scene's light follows its view
  lines::HachureParams hachures;  // style.method, style.tone, style.pen_width_mm, style.hachure_*
  bool facetsPerPixelGiven =
      false;  // tessellation.facets_per_pixel set (else hachures follow the pen)
  lines::MaskParams mask;
  double svgWidthStepPt = 0.25;  // output.svg_width_step_pt
  // [pens]: the pen (by name, in the machine profile) of each layer, and the
  // pens' drawing order; they apply where the drawing is made for a machine.
  std::map<std::string, std::string> layerPens;  // pens.form-lines = "fine", ...
  std::vector<std::string> penOrder;             // pens.order
};

// With hachures, why the pen is too wide for the page (at most a 50th of its
// shorter side: room for lines), as the end of a message after the key; else nullopt.
std::optional<std::string> PenTooWide(const Scene& scene);

// Loads and validates a scene file.
Scene LoadScene(const std::string& path);

// Parses scene text; relative paths resolve against the folder of `name`. For tests.
Scene ParseScene(const std::string& text, const std::string& name);

}  // namespace penrelief::scene
