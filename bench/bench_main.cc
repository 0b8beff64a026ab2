// penrelief_bench: speed against error for each stage, on the bundled Zion
// scene. Prints Markdown tables; writes CSV, Markdown and PNG plots to --out.
// Times are medians of --runs runs (the machine is shared and noisy).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "bench/bench.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace penrelief::bench {
namespace {

const char* kUsage =
    "usage: penrelief_bench [--scene SCENE.toml] [--runs N] [--out DIR] [--only NAME] [--dems "
    "DIR]\n"
    "  NAME: tessellation, topology, render, figures, toolpath, gl, simwindow (needs DISPLAY),\n"
    "        hachures, hachures_speed, farfield, bigdem, hostile\n"
    "  --dems DIR: where bigdem derives its DEMs from data/ (kept; default "
    "/tmp/penrelief_bench_dems)\n";

}  // namespace
}  // namespace penrelief::bench

int main(int argc, char** argv) {
  using namespace penrelief::bench;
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
  const std::map<std::string, std::function<void(const Options&)>> benches = {
      {"tessellation", BenchTessellation},
      {"topology", BenchTopology},
      {"render", BenchRender},
      {"figures", BenchFigures},
      {"toolpath", BenchToolpath},
      {"gl", BenchGl},
      {"simwindow", BenchSimWindow},
      {"hachures", BenchHachures},
      {"hachures_speed", BenchHachuresSpeed},
      {"farfield", BenchFarField},
      {"bigdem", BenchBigDem},
      {"hostile", BenchHostile},
  };
  try {
    if (!opt.out.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(opt.out, ec);
      penrelief::CheckOutputPath(opt.out + "/x", "benchmark results");
    }
    // hachures_speed is a part of hachures, run alone only when asked for.
    for (const auto& [name, run] : benches)
      if (only.empty() ? name != "hachures_speed" : only == name) run(opt);
  } catch (const penrelief::Error& e) {
    std::fprintf(stderr, "penrelief_bench: error: %s\n", e.what());
    return e.exitCode();
  }
  return 0;
}
