// Every scene key once: its name, type, range or choices, default and a
// one-line doc. LoadScene reads the scene through this registry, the starter
// scene and the preview's saved scene write their keys and comments from it,
// and `penrelief scene --keys` prints it as the scene-key reference, so a key
// cannot exist in one of them and not in the others.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/config.h"
#include "render/scene/scene.h"

namespace penrelief::scene {

enum class KeyKind { Number, Integer, Bool, String, Path, Choice, NumberArray };

struct SceneKey {
  std::string name;  // dotted, as in the file: "style.light_azimuth_deg"
  KeyKind kind = KeyKind::Number;
  Range range;                       // Number, Integer and NumberArray elements
  std::vector<std::string> choices;  // Choice
  size_t count = 0;                  // NumberArray: exactly this many numbers (0: any)
  std::string doc;                   // one line, for users
  // What the default says when the key has no value of its own ("required",
  // "the DEM's own"); empty: the default Scene's value as TOML.
  std::string defaultNote;
  // Reads the key into the scene (range-checked through ConfigFile). Keys read
  // together with others under conditions (the view's placement, the page)
  // have none here and are read by LoadScene itself.
  std::function<void(ConfigFile& cfg, const SceneKey& key, Scene& scene)> read;
  // The scene's value as TOML text; empty when the key is unset (an optional
  // key) or has no single value to write back.
  std::function<std::string(const Scene& scene)> show;
};

// In the order the reference lists them: [dem], [grid], [view],
// [tessellation], [style], [mask], [output].
const std::vector<SceneKey>& SceneKeys();

// The key of that name; a missing name is a programming error (it throws).
const SceneKey& SceneKeyNamed(std::string_view name);

// The default as the reference states it: defaultNote, or show(Scene{}).
std::string DefaultText(const SceneKey& key);

// The key's type and allowed values in words ("number in [0, 90]").
std::string Describe(const SceneKey& key);

// `field = value   # doc` for the key's table in a scene file; with
// `commented`, the line is an example the user may uncomment.
std::string KeyLine(const SceneKey& key, const std::string& value, bool commented = false);

// The reference: one Markdown table row per key (key, default, allowed, doc).
std::string SceneKeysMarkdown();

// A number as TOML, in the shortest form that reads back to the same double.
std::string TomlNumber(double v);
// A string as a TOML basic string.
std::string TomlString(const std::string& s);

}  // namespace penrelief::scene
