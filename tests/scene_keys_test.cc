// The scene-key registry: every key it lists is read, written back and
// range-checked as it says, and a scene can hold no key outside it.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/config.h"
#include "core/error.h"
#include "render/scene/scene.h"
#include "render/scene/scene_keys.h"
#include "render/scene/scene_toml.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

using scene::KeyKind;
using scene::SceneKey;
using scene::SceneKeys;

// Keys set another way in the "other way" scene (see Scenes()).
const std::set<std::string> kOtherWay = {"view.lon", "view.lat", "view.height_above_ground_m",
                                         "view.look_at"};
const std::set<std::string> kOneWay = {"view.easting_m", "view.northing_m", "view.elevation_m",
                                       "view.azimuth_deg", "view.altitude_deg"};

// A valid value inside the key's range that differs from its default, as TOML.
std::string ValueFor(const SceneKey& k) {
  const std::string def = k.show ? k.show(scene::Scene{}) : "";
  if (k.name == "dem.path") return "\"dem.tif\"";
  if (k.name == "dem.vertical_unit") return "\"ft\"";
  if (k.name == "dem.crs") return "\"EPSG:4326\"";
  if (k.name == "grid.extent") return "[1000.0, 2000.0, 5000.0, 7000.0]";
  if (k.name == "dem.epsg") return "32612";
  if (k.name == "style.max_tone") return "0.9";  // above min_tone's value
  switch (k.kind) {
    case KeyKind::Number:
    case KeyKind::Integer: {
      const Range& r = k.range;
      const bool lo = r.lo > -1e299, hi = r.hi < 1e299;
      double v = lo && hi ? r.lo + 0.37 * (r.hi - r.lo)
                 : lo     ? r.lo + 1.5
                 : hi     ? r.hi - 1.5
                          : 123.25;
      if (k.kind == KeyKind::Integer) {
        v = std::ceil(v);
        std::string s = std::to_string(static_cast<long long>(v));
        if (s == def) s = std::to_string(static_cast<long long>(v) + 1);
        return s;
      }
      std::string s = scene::TomlNumber(v);
      return s == def ? scene::TomlNumber(v * 0.9 + (lo ? 0.1 * r.lo : 0.0)) : s;
    }
    case KeyKind::Bool:
      return def == "true" ? "false" : "true";
    case KeyKind::Choice:
      for (const std::string& c : k.choices)
        if ("\"" + c + "\"" != def) return "\"" + c + "\"";
      return def;
    case KeyKind::NumberArray:
      return "[400000.5, 4000000.25]";
    case KeyKind::StringArray:
      return "[\"fine\", \"blue\"]";
    case KeyKind::String:
    case KeyKind::Path:
      return "\"x\"";
  }
  return {};
}

// A scene file setting every key but those of `skip`, each to ValueFor.
std::string EveryKey(const std::set<std::string>& skip) {
  std::string text, table;
  for (const SceneKey& k : SceneKeys()) {
    if (skip.count(k.name)) continue;
    const std::string section = k.name.substr(0, k.name.find('.'));
    if (section != table) text += "\n[" + (table = section) + "]\n";
    text += k.name.substr(section.size() + 1) + " = " + ValueFor(k) + "\n";
  }
  return text;
}

TEST(SceneKeys, NamesAreUniqueDottedAndDocumented) {
  std::set<std::string> names;
  const std::set<std::string> tables = {"dem",   "grid", "view",   "tessellation",
                                        "style", "mask", "output", "pens"};
  for (const SceneKey& k : SceneKeys()) {
    EXPECT_TRUE(names.insert(k.name).second) << k.name;
    EXPECT_TRUE(tables.count(k.name.substr(0, k.name.find('.')))) << k.name;
    EXPECT_FALSE(k.doc.empty()) << k.name;
    if (k.kind == KeyKind::Choice) {
      EXPECT_GE(k.choices.size(), 2u) << k.name;
    }
  }
  EXPECT_GE(names.size(), 60u);
}

TEST(SceneKeys, EveryKeyIsReadAndWrittenBackAsSet) {
  // Both ways of placing the view, each in its own scene.
  for (const std::set<std::string>& skip : {kOtherWay, kOneWay}) {
    const std::string text = EveryKey(skip);
    scene::Scene s = scene::ParseScene(text, "/tmp/every.toml");
    for (const SceneKey& k : SceneKeys()) {
      if (skip.count(k.name) || !k.show || k.name == "dem.path") continue;
      EXPECT_EQ(k.show(s), ValueFor(k)) << k.name << " in\n" << text;
    }
  }
}

TEST(SceneKeys, DefaultsAreTheSceneStructsOwn) {
  scene::Scene s = scene::ParseScene(
      "[dem]\npath = \"d.tif\"\n[view]\neasting_m = 1.0\nnorthing_m = 2.0\nelevation_m = 3.0\n",
      "/tmp/min.toml");
  const scene::Scene def;
  for (const SceneKey& k : SceneKeys()) {
    if (!k.show || kOneWay.count(k.name) || k.name == "dem.path") continue;
    EXPECT_EQ(k.show(s), k.show(def)) << k.name;
  }
}

TEST(SceneKeys, OutOfRangeValuesAreErrorsNamingKeyAndLine) {
  int checked = 0;
  for (const SceneKey& k : SceneKeys()) {
    if (k.kind != KeyKind::Number && k.kind != KeyKind::Integer) continue;
    if (!(k.range.hi < 1e299)) continue;
    const double bad = k.range.hi + (k.kind == KeyKind::Integer ? 1 : 1e-3 * (1 + k.range.hi));
    const std::string badText = k.kind == KeyKind::Integer
                                    ? std::to_string(static_cast<long long>(bad))
                                    : scene::TomlNumber(bad);
    std::string text = EveryKey(kOtherWay.count(k.name) ? kOneWay : kOtherWay);
    const std::string field = k.name.substr(k.name.find('.') + 1) + " = ";
    const size_t at = text.find("\n" + field) + 1;
    ASSERT_NE(at, 0u) << k.name;
    text.replace(at, text.find('\n', at) - at, field + badText);
    try {
      scene::ParseScene(text, "/tmp/bad.toml");
      ADD_FAILURE() << k.name << " = " << badText << " was accepted";
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(k.name), std::string::npos) << msg;
      EXPECT_NE(msg.find("/tmp/bad.toml:"), std::string::npos) << msg;
      EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
    }
    ++checked;
  }
  EXPECT_GE(checked, 30);
}

TEST(SceneKeys, ReadingAKeyOutsideTheDeclaredOnesIsAProgrammingError) {
  ConfigFile c = ConfigFile::Parse("[a]\nx = 1\n", "t.toml");
  c.Declare({"a.x"});
  EXPECT_EQ(c.Number("a.x", 0, Range::Any()), 1.0);
  EXPECT_THROW(c.Number("a.y", 0, Range::Any()), std::logic_error);
}

TEST(SceneKeys, ASavedSceneRestatesEveryViewTessellationAndStyleKey) {
  test::ScratchDir dir;
  const std::string base = dir.Write("base.toml", EveryKey(kOtherWay));
  scene::Scene s = scene::LoadScene(base);
  scene::Scene back = scene::LoadScene(dir.Write("saved.toml", scene::SceneToToml(s, base)));
  for (const SceneKey& k : SceneKeys()) {
    if (!k.show) continue;
    EXPECT_EQ(k.show(back), k.show(s)) << k.name;
  }
  const std::string saved = scene::SceneToToml(s, base);
  EXPECT_NE(saved.find("method = \"hachures\""), std::string::npos) << saved;
}

TEST(SceneKeys, TheReferenceListsEveryKeyWithItsDefault) {
  const std::string md = scene::SceneKeysMarkdown();
  for (const SceneKey& k : SceneKeys()) {
    const size_t row = md.find("| `" + k.name + "` | ");
    ASSERT_NE(row, std::string::npos) << k.name;
    EXPECT_EQ(
        md.compare(row + k.name.size() + 7, scene::DefaultText(k).size(), scene::DefaultText(k)), 0)
        << k.name;
  }
}

}  // namespace
}  // namespace penrelief
