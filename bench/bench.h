// The benchmarks: each prints its tables, and with an output folder writes
// one page per bench (BENCH.md: the machine, the load, its tables and charts),
// each table as CSV, and each chart as PNG drawn by gnuplot from that CSV.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bench/table.h"

namespace penrelief::bench {

// The page of the bench that runs: its tables and charts, in the order emitted.
struct Page {
  std::string body;
};

struct Options {
  std::string scene = std::string(PENRELIEF_SOURCE_DIR) + "/scenes/zion.toml";
  int runs = 5;
  std::string out;      // folder for the pages, CSV and charts; empty: print only
  std::string scratch;  // folder for what a bench makes on the way (jobs, plots); removed after
  // Where the big-DEM bench derives its files (data/SOURCES.md), kept between runs.
  std::string dems = "/tmp/penrelief_bench_dems";
  std::shared_ptr<Page> page = std::make_shared<Page>();
};

// Prints the table under its heading, adds it to the page and writes NAME.csv.
void Emit(const Options& opt, const std::string& name, const std::string& heading, const Table& t);
// Draws NAME.png from the CSV of the table NAME with gnuplot
// (bench/charts/NAME.gp) and adds it to the page.
void EmitChart(const Options& opt, const std::string& name, const std::string& caption);

// One `penrelief ARGS...` process as a user runs it (its output to
// /dev/null): wall seconds from fork to exit and peak RSS in MB (what
// /usr/bin/time -f %M gives); seconds < 0 when it failed. Linux folds the
// forking process's resident pages into its child's peak, so this runs while
// the bench is still small.
struct CliRun {
  double seconds = -1.0, peakMb = -1.0;
};
CliRun RunPenrelief(const std::vector<std::string>& args);

// Terrain model: facets_per_pixel against stage times and screen error.
void BenchTessellation(const Options& opt);
// Topology: the tessellation's own connectivity against CGAL Delaunay (plain and jittered).
void BenchTopology(const Options& opt);
// Drawing: Figure 13 from the command line and stage by stage, and mask
// resolution against visibility.
void BenchRender(const Options& opt);
// The paper's Figures 13-17: where each one's line weight goes (and their PNGs).
void BenchFigures(const Options& opt);
// Far field: whole-DEM views (bench/scenes/): time, peak RSS, facets per covered pixel, error.
void BenchFarField(const Options& opt);
// The far-field bench's child process (`penrelief_bench --farfield-child SCENE RUNS`):
// prints its median seconds, facets, covered pixels, max error and peak RSS MB.
int FarFieldChild(const std::string& scenePath, int runs);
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
// Pen first: the default drawings on the simulated paper (blacks, tone, light, seams, time).
void BenchPen(const Options& opt);
// Hostile input: coincident ends, stars, long diagonals, <use> fan-out (issue 14 targets).
void BenchHostile(const Options& opt);

// The served plotter: plot_a4 through a pty at --speed 0 against in process
// (with the link's own cost), and a seeded campaign of a hundred faults.
void BenchFaults(const Options& opt);

}  // namespace penrelief::bench
