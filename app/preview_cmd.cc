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

CommandSpec PreviewSpec() {
  CommandSpec spec{"preview",
                   "penrelief preview SCENE.toml [--machine M.toml] [--frames N] "
                   "[--screenshot shot.png] [--stats pv.json] [--script events.txt] "
                   "[--out STEM] [--width W --height H] [--coarse auto|cpu|gl] [--no-ui]",
                   1,
                   {"--frames", "--screenshot", "--stats", "--script", "--machine", "--out",
                    "--width", "--height", "--coarse"},
                   {"--no-ui"},
                   {}};
  spec.brief = "the drawing in a window: orbit, pan, zoom, restyle, save, export";
  spec.summary =
      "Show the scene's drawing in a window: drag to orbit, right-drag to pan, scroll to zoom, "
      "sliders to restyle; S saves the view as a scene, E also exports the drawing.";
  spec.Describe("--machine",
                "draw no line narrower than this machine's pen, and estimate the "
                "plot time; E also writes STEM.gcode",
                "", "MACHINE.toml")
      .Describe("--frames", "draw N frames without waiting for input, then exit", "", "N")
      .Describe("--screenshot", "with --frames: save the last frame", "", "OUT.png")
      .Describe("--stats", "with --frames: frame times by kind and stage (JSON)", "", "OUT.json")
      .Describe("--script", "replay timed events, one a line (FRAME drag|pan|scroll|key|set ...)",
                "", "EVENTS.txt")
      .Describe("--out", "where S and E save: STEM.toml, STEM.svg, STEM.gcode", "preview", "STEM")
      .Describe("--width", "the window's width in pixels, with --height",
                "the page at one pixel a pixel, within 1600 x 1000", "PX")
      .Describe("--height", "the window's height in pixels, with --width", "", "PX")
      .Describe("--coarse",
                "who draws the frames while the mouse moves; auto is cpu on a software "
                "rasterizer, else gl",
                "auto", "auto|cpu|gl")
      .Describe("--no-ui", "hide the panel (H toggles it)");
  return spec;
}

int RunPreview(const std::vector<std::string>& argv) {
  ParsedArgs args = ParseArgs(PreviewSpec(), argv);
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
