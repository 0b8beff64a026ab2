// penrelief_bench: speed against error for each stage, on the bundled data.
// Prints Markdown tables; with --out writes one page per bench (the machine,
// its load, the tables and charts), each table as CSV, and an index page.
// Times are medians of --runs runs (the machine is shared and noisy).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "bench/bench.h"
#include "bench/page.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace penrelief::bench {
namespace {

const char* kUsage =
    "usage: penrelief_bench [--scene SCENE.toml] [--runs N] [--out DIR] [--only NAME] [--dems "
    "DIR]\n"
    "  NAME: tessellation, topology, render, figures, toolpath, gl, simwindow (needs DISPLAY),\n"
    "        hachures, hachures_speed, farfield, bigdem (only alone), hostile, pen, faults (only\n"
    "        alone)\n"
    "  --dems DIR: where bigdem derives its DEMs from data/ (kept; default "
    "/tmp/penrelief_bench_dems)\n";

struct Bench {
  const char* name;
  const char* title;
  const char* what;
  std::function<void(const Options&)> run;
  bool alone = false;  // minutes long: run by --only NAME, not in a whole run
};

const std::vector<Bench>& Benches() {
  static const std::vector<Bench> benches = {
      {"tessellation", "Tessellation",
       "The Zion scene at 1600 x 1000: facets per pixel against the mesh pipeline's time and "
       "the screen error from the exact surface, over the facets the view sees (the worst over "
       "every facet, hidden ones too, beside it).",
       BenchTessellation},
      {"topology", "Topology",
       "The tessellation's own connectivity against CGAL's Delaunay triangulation, with and "
       "without sample jitter: time, error, and how drainage directions snap to the grid.",
       BenchTopology},
      {"render", "Drawing stages",
       "Figure 13 at 1600 x 1000 from the command line (a process a run, as a user runs it), "
       "from DEM to SVG and PNG stage by stage, and what the mask's resolution does to "
       "visibility.",
       BenchRender},
      {"figures", "The paper's figures",
       "Figures 13 to 17 at 800 x 500 px: where the line weight goes, measured over every "
       "visible drainage edge by its own slope and downhill direction.",
       BenchFigures},
      {"toolpath", "Toolpath",
       "Pen lifts, pen-up travel and plot time (the firmware's own planner) for the input "
       "order, greedy nearest neighbour, a vpype-like linemerge + linesort and the final order, "
       "the time ordering takes, the improvement's work bound, and the simplification tolerance.",
       BenchToolpath},
      {"gl", "The GL back end",
       "The GL path beside the CPU path in the same run (headless EGL): agreement on every "
       "bundled figure, then stage and preview frame times on fig13.",
       BenchGl},
      {"simwindow", "The simulator window",
       "The simulator window under Xvfb: frame times, the last frame against the headless ink, "
       "and starvation beside a headless run.",
       BenchSimWindow},
      {"hachures", "Hachures",
       "Hachures beside the paper's drainage form lines, drawn for the pen (render --machine) "
       "and plotted on the simulator: tone, spacing, direction, continuity and plot time; and "
       "the silhouettes as contour generator or facet edges.",
       BenchHachures},
      {"hachures_speed", "Hachure speed",
       "Figure 13's view at 1600 x 1000 with hachures, DEM to SVG in process, stage by stage.",
       BenchHachuresSpeed},
      {"farfield", "Far field",
       "Views across whole DEMs (bench/scenes/) at 1600 x 1000, each in a child process: time, "
       "peak memory, facets per covered pixel and the screen error of the seen facets.",
       BenchFarField},
      {"bigdem", "Big DEMs",
       "N57E011 at 30, 10 and 5 m (gdalwarp from data/, as data/SOURCES.md says), tiled, with "
       "overviews, as a COG and as a VRT of 16 tiles, drawn with one view: time and peak "
       "memory of one render each.",
       BenchBigDem, true},
      {"hostile", "Hostile input",
       "Toolpath time on SVGs made to be slow: coincident copies, stars, long diagonals, "
       "<use> fan-out.",
       BenchHostile},
      {"faults", "Faults on the served plotter",
       "Seeded faults (link closed, stalls, resets, noise, power cycles) while plot_a4 streams "
       "through the served simulator on a pty, each resumed: recovery, skipped or doubled "
       "strokes, the final paper against an uninterrupted run; and the served plot's speed.",
       BenchFaults, true},
      {"pen", "The pen drawing a user gets",
       "The demo, the Zion map and render DEM on bundled DEMs, plotted on the simulator: dark "
       "area, tone against the target, hachure end alignment, plot time; and the preview "
       "against the paper.",
       BenchPen},
  };
  return benches;
}

// OUT/README.md: one line per bench page.
void WriteIndex(const std::string& out) {
  std::string text =
      "# Benchmarks\n\n<!-- Written by penrelief_bench (bench/); `./dev.sh bench` rewrites "
      "every page here. -->\n\nEach page holds its bench's latest tables and charts, with the "
      "machine and its load; `./dev.sh bench` runs them all and rewrites the pages, "
      "`penrelief_bench --only NAME --out docs/bench` one of them. Benchmarks are not tests: "
      "CI does not run them.\n\n";
  for (const Bench& b : Benches())
    text += std::string("- [") + b.title + "](" + b.name + ".md): " + b.what + "\n";
  WriteFileAtomic(out + "/README.md", text);
}

// Runs one bench and, with an output folder, writes its page.
void RunBench(const Bench& b, Options opt) {
  opt.page = std::make_shared<Page>();
  const std::string loadBefore = LoadAverage();
  b.run(opt);
  if (!opt.out.empty() && !opt.page->body.empty())
    WritePage(opt, {b.name, b.title, b.what, loadBefore});
}

}  // namespace
}  // namespace penrelief::bench

int main(int argc, char** argv) {
  using namespace penrelief::bench;
  if (argc == 4 && std::string(argv[1]) == "--farfield-child")
    return FarFieldChild(argv[2], std::atoi(argv[3]));
  Options opt;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "penrelief_bench: %s needs a value\n%s", a.c_str(), kUsage);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--scene")
      opt.scene = value();
    else if (a == "--runs")
      opt.runs = std::atoi(value().c_str());
    else if (a == "--out")
      opt.out = value();
    else if (a == "--only")
      only = value();
    else if (a == "--dems")
      opt.dems = value();
    else {
      std::fprintf(stderr, "penrelief_bench: unknown argument '%s'\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  if (opt.runs < 1) opt.runs = 1;
  bool known = only.empty();
  for (const Bench& b : Benches()) known = known || only == b.name;
  if (!known) {
    std::fprintf(stderr, "penrelief_bench: no bench '%s'\n%s", only.c_str(), kUsage);
    return 2;
  }
  char scratch[] = "/tmp/penrelief_bench.XXXXXX";
  if (!mkdtemp(scratch)) {
    std::fprintf(stderr, "penrelief_bench: error: cannot make a scratch folder in /tmp\n");
    return 1;
  }
  opt.scratch = scratch;
  int rc = 0;
  try {
    if (!opt.out.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(opt.out, ec);
      penrelief::CheckOutputPath(opt.out + "/x", "benchmark results");
      WriteIndex(opt.out);
    }
    for (const Bench& b : Benches())
      if (only.empty() ? !b.alone : only == b.name) RunBench(b, opt);
  } catch (const penrelief::Error& e) {
    std::fprintf(stderr, "penrelief_bench: error: %s\n", e.what());
    rc = e.exitCode();
  }
  std::error_code ec;
  std::filesystem::remove_all(opt.scratch, ec);
  return rc;
}
