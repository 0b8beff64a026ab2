#include "render/scene/scene_toml.h"

#include <filesystem>

#include "render/scene/scene_keys.h"

namespace penrelief::scene {

std::string SceneToToml(const Scene& s, const std::string& extendsPath) {
  std::string t = "# Saved by penrelief preview; render reproduces this view and style.\n";
  t += "extends = " +
       TomlString(std::filesystem::absolute(extendsPath).lexically_normal().string()) + "\n";
  // Every view, tessellation and style key the scene has a value for; the
  // view's other placements (lon/lat, height above ground, look_at) were
  // resolved into the easting, northing, elevation and angles written here.
  std::string table;
  for (const SceneKey& key : SceneKeys()) {
    const std::string section = key.name.substr(0, key.name.find('.'));
    if (section != "view" && section != "tessellation" && section != "style") continue;
    const std::string value = key.show ? key.show(s) : std::string();
    if (value.empty()) continue;
    if (section != table) t += "\n[" + (table = section) + "]\n";
    t += key.name.substr(section.size() + 1) + " = " + value + "\n";
  }
  return t;
}

}  // namespace penrelief::scene
