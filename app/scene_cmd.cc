// penrelief scene: a DEM's default view written as a commented starter scene.
#include <cstdio>

#include "app/cli.h"
#include "app/report.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "render/scene/starter_scene.h"

namespace penrelief::app {

CommandSpec SceneSpec() {
  CommandSpec spec{"scene", "penrelief scene DEM [--crs CRS] [-o my.toml]",
                   1,       {"-o", "--crs"},
                   {},      {{"--output", "-o"}}};
  spec.brief = "write a DEM's default view as a commented starter scene";
  spec.summary =
      "Write the view `penrelief render DEM` draws (the whole DEM from the south-east, 30 "
      "degrees down) as a commented starter scene to edit; to stdout without -o.";
  spec.Describe("-o", "the scene file to write", "stdout", "OUT.toml")
      .Describe("--crs", "the CRS of a raster that has none, written as dem.crs", "", "CRS");
  return spec;
}

int RunScene(const std::vector<std::string>& argv) {
  ParsedArgs args = ParseArgs(SceneSpec(), argv);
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
