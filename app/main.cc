// penrelief: pen-and-ink terrain illustration from real elevation data
// (Mower 2010), drawn on pen plotters. One file per subcommand; each is a
// thin shell over the libraries.
#include <cstdio>
#include <new>
#include <string>
#include <vector>

#include "app/cli.h"
#include "core/error.h"
#include "core/safe_text.h"

namespace {

const char* kUsage =
    "usage: penrelief COMMAND ...\n"
    "  render SCENE.toml -o out.svg [--png out.png] [--strokes out.json] [--stats stats.json]\n"
    "         [--backend cpu|gl]\n"
    "      draw the scene: silhouettes and form lines as SVG, an ink preview, a stroke dump, "
    "stats\n"
    "  render DEM -o out.svg [--png out.png] [--crs CRS] ...\n"
    "      draw a DEM without a scene: the whole of it from the south-east, 30 degrees down\n"
    "  scene DEM [--crs CRS] [-o my.toml]\n"
    "      write that default view as a commented starter scene (to stdout without -o)\n"
    "  toolpath IN.json|IN.svg --machine machines/X.toml -o out.gcode [--svg plan.svg] "
    "[--stats stats.json]\n"
    "      chain, simplify, split into pen passes and order a drawing; write GRBL G-code\n"
    "  mesh SCENE.toml -o mesh.ply [--png shaded.png] [--stats stats.json]\n"
    "      build the scene's terrain mesh; write it as PLY, a shaded preview and stats\n"
    "  simulate JOB.gcode [--machine M.toml] [--png ink.png] [--trace t.svg|t.json]\n"
    "           [--report r.json] [--speed F]    |    simulate --pty [--machine M.toml] ...\n"
    "      run a job on the virtual GRBL plotter, or serve it on a pty (prints the device path)\n"
    "  plot JOB.gcode (--port DEVICE [--baud N] | --sim [--png ink.png] [--report r.json])\n"
    "       [--machine M.toml] [--resume] [--send-and-wait] [--verbose]\n"
    "      stream a job to a GRBL plotter (or the simulator); Ctrl-C pauses, --resume continues\n"
    "  preview SCENE.toml [--machine M.toml] [--frames N --screenshot shot.png --stats pv.json]\n"
    "          [--script events.txt] [--out STEM] [--no-ui]\n"
    "      the drawing in a window: orbit, pan, zoom, restyle; S saves the view, E exports it\n"
    "  ports\n"
    "      list serial ports and USB devices, plotter controllers first\n"
    "  demo [--out DIR] [--scene SCENE.toml]\n"
    "      the whole chain into DIR (default out/): render the paper's Figure 13, make its\n"
    "      toolpath for the default machine, and plot it on the simulator\n"
    "penrelief COMMAND --help lists a command's options and defaults; penrelief --version\n";

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "-h" || args[0] == "--help" || args[0] == "help") {
    std::fputs(kUsage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version" || args[0] == "-V") {
    std::printf("penrelief %s\n", PENRELIEF_VERSION);
    return 0;
  }
  std::string command = args[0];
  args.erase(args.begin());
  try {
    if (command == "mesh") return penrelief::app::RunMesh(args);
    if (command == "render") return penrelief::app::RunRender(args);
    if (command == "toolpath") return penrelief::app::RunToolpath(args);
    if (command == "simulate") return penrelief::app::RunSimulate(args);
    if (command == "plot") return penrelief::app::RunPlot(args);
    if (command == "ports") return penrelief::app::RunPorts(args);
    if (command == "demo") return penrelief::app::RunDemo(args);
    if (command == "preview") return penrelief::app::RunPreview(args);
    if (command == "scene") return penrelief::app::RunScene(args);
    std::fprintf(stderr, "penrelief: unknown command %s\n%s", penrelief::Quote(command).c_str(),
                 kUsage);
    return 2;
  } catch (const penrelief::app::HelpRequested& h) {
    std::fputs(h.text.c_str(), stdout);
    return 0;
  } catch (const penrelief::Error& e) {
    // Whatever a message quotes, it prints as one line without terminal controls.
    std::fprintf(stderr, "penrelief: error: %s\n", penrelief::OneLine(e.what()).c_str());
    return e.exitCode();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "penrelief: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "penrelief: internal error: %s\n", penrelief::OneLine(e.what()).c_str());
    return 1;
  }
}
