// penrelief scene: a DEM's default view written as a commented starter scene.
#include <cstdio>

#include "app/cli.h"
#include "app/report.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "render/scene/scene_keys.h"
#include "render/scene/starter_scene.h"

namespace penrelief::app {

int RunScene(const std::vector<std::string>& argv) {
  CommandSpec spec{
      "scene",    "penrelief scene DEM [--crs CRS] [-o my.toml]  |  penrelief scene --keys",
      1,          {"-o", "--crs"},
      {"--keys"}, {{"--output", "-o"}}};
  spec.standalone = {"--keys"};
  spec.Describe("--keys",
                "print every scene key with its default, allowed values and meaning "
                "(Markdown), and exit");
  ParsedArgs args = ParseArgs(spec, argv);
  if (args.Flag("--keys")) {
    if (!args.positional.empty()) ThrowUsage("scene: --keys takes no DEM");
    std::fputs(scene::SceneKeysMarkdown().c_str(), stdout);
    return 0;
  }
  const std::string& dem = args.positional[0];
  if (scene::IsSceneFile(dem))
    ThrowUsage("scene: " + dem + " is a scene file; give the DEM it should show");
  std::optional<std::string> out = args.Value("-o");
  if (out) CheckOutputPaths({{*out, "the scene"}});
  std::string text = scene::StarterSceneText(dem, args.Value("--crs"));
  if (out) {
    WriteFileAtomic(*out, text);
    std::fprintf(stderr, "penrelief scene: wrote %s\n", out->c_str());
  } else {
    std::fputs(text.c_str(), stdout);
  }
  return 0;
}

}  // namespace penrelief::app
