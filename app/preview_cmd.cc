// penrelief preview: the scene's preview window (viewer/preview_window.h) from
// the command line.
#include <cstdlib>
#include <string>
#include <vector>

#include "app/cli.h"
#include "app/report.h"
#include "core/error.h"
#include "viewer/preview_window.h"

namespace penrelief::app {

int RunPreview(const std::vector<std::string>& argv) {
  CommandSpec spec{"preview",
                   "penrelief preview SCENE.toml [--machine M.toml] [--frames N] "
                   "[--screenshot shot.png] [--stats pv.json] [--script events.txt] "
                   "[--out STEM] [--width W --height H] [--coarse auto|cpu|gl] [--no-ui]",
                   1,
                   {"--frames", "--screenshot", "--stats", "--script", "--machine", "--out",
                    "--width", "--height", "--coarse"},
                   {"--no-ui"},
                   {}};
  ParsedArgs args = ParseArgs(spec, argv);
  viewer::PreviewOptions o;
  o.scenePath = args.positional[0];
  auto integer = [&](const char* key, int lo) {
    std::optional<std::string> v = args.Value(key);
    if (!v) return -1;
    char* end = nullptr;
    long n = std::strtol(v->c_str(), &end, 10);
    if (end == v->c_str() || *end || n < lo || n > 100000)
      ThrowUsage(std::string("preview: ") + key + " must be a whole number from " +
                 std::to_string(lo) + ", not '" + *v + "'");
    return static_cast<int>(n);
  };
  o.frames = integer("--frames", 1);
  o.width = integer("--width", 1);
  o.height = integer("--height", 1);
  if ((o.width > 0) != (o.height > 0)) ThrowUsage("preview: give --width and --height together");
  o.screenshot = args.Value("--screenshot");
  o.stats = args.Value("--stats");
  o.script = args.Value("--script");
  o.machine = args.Value("--machine");
  o.outStem = args.Value("--out").value_or("preview");
  o.noUi = args.Flag("--no-ui");
  o.coarse = args.Value("--coarse").value_or("auto");
  if (o.coarse != "auto" && o.coarse != "cpu" && o.coarse != "gl")
    ThrowUsage("preview: --coarse must be auto, cpu or gl, not '" + o.coarse + "'");
  if ((o.screenshot || o.stats) && o.frames < 0)
    ThrowUsage("preview: --screenshot and --stats need --frames N");
  CheckOutputPaths({{o.screenshot.value_or(""), "the screenshot"},
                    {o.stats.value_or(""), "the stats"},
                    {o.outStem + ".toml", "the saved scene"}});
  return viewer::RunPreviewWindow(o);
}

}  // namespace penrelief::app
