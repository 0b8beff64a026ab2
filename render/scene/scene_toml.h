// A scene written back as TOML: `extends` the scene it came from and restates
// every view, style and tessellation setting, each number in the shortest form
// that reads back to the same double, so LoadScene of it rebuilds the scene
// exactly (the preview's "save view").
#pragma once

#include <string>

#include "render/scene/scene.h"

namespace penrelief::scene {

// Precondition: `extendsPath` names a scene file whose dem, grid, mask and
// output settings are the scene's (its own path, usually).
std::string SceneToToml(const Scene& scene, const std::string& extendsPath);

}  // namespace penrelief::scene
