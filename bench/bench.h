// The benchmarks: each prints its tables and writes them (and plots) under Options::out.
#pragma once

#include <string>
#include <vector>

#include "bench/plot.h"
#include "bench/table.h"

namespace penrelief::bench {

struct Options {
  std::string scene = std::string(PENRELIEF_SOURCE_DIR) + "/scenes/zion.toml";
  int runs = 5;
  std::string out;  // folder for CSV, Markdown and PNG; empty: print only
  // Where the big-DEM bench derives its files (data/SOURCES.md), kept between runs.
  std::string dems = "/tmp/penrelief_bench_dems";
};

// Writes NAME.md and NAME.csv (and prints the Markdown with a heading).
void Emit(const Options& opt, const std::string& name, const std::string& heading, const Table& t);
// Writes NAME.png when an output folder is set.
void EmitPlot(const Options& opt, const std::string& name, const ChartSpec& spec,
              const std::vector<Series>& series);

// Terrain model: facets_per_pixel against stage times and screen error.
void BenchTessellation(const Options& opt);
// Topology: the tessellation's own connectivity against CGAL Delaunay (plain and jittered).
void BenchTopology(const Options& opt);
// Drawing: Figure 13 stage timings, and mask resolution against visibility.
void BenchRender(const Options& opt);
// The paper's Figures 13-17: where each one's line weight goes (and their PNGs).
void BenchFigures(const Options& opt);
// Far field: whole-DEM views (bench/scenes/): time, peak RSS, facets per covered pixel, error.
void BenchFarField(const Options& opt);
// Big DEMs: N57E011 at 30, 10 and 5 m, tiled, COG and a 16-tile VRT: time and peak RSS.
void BenchBigDem(const Options& opt);
// Toolpath: order quality and time on Figure 13 and random line sets; simplification.
void BenchToolpath(const Options& opt);
// The GL back end beside the CPU path: agreement per figure, and stage and preview frame times.
void BenchGl(const Options& opt);
// The simulator window under Xvfb: frame time, last frame vs ink, starvation beside headless.
void BenchSimWindow(const Options& opt);
// Hachures beside drainage for the pen: tone, spacing, direction, continuity,
// plot time (through the penrelief binary and its simulator), and speed.
void BenchHachures(const Options& opt);
// The speed part of BenchHachures alone (the Figure 13 view at 1600 x 1000).
void BenchHachuresSpeed(const Options& opt);
// Hostile input: coincident ends, stars, long diagonals, <use> fan-out (issue 14 targets).
void BenchHostile(const Options& opt);

}  // namespace penrelief::bench
