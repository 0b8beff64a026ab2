// Toolpath benchmarks: pen-up travel, pen lifts and estimated plot time for
// the input order, greedy nearest neighbour, the vpype-like baseline
// (linemerge + linesort) and the final order, with the time ordering took; and
// what the simplification tolerance does to size and deviation.
#include <cmath>
#include <cstdio>
#include <random>

#include "bench/bench.h"
#include "core/timer.h"
#include "machine/estimate.h"
#include "machine/profile.h"
#include "render/lines/stroke_io.h"
#include "render/scene/pipeline.h"
#include "toolpath/strokes_json.h"
#include "toolpath/toolpath.h"

namespace penrelief::bench {
namespace {

// Random straight segments (1 to 3 mm) on an A4 page: the classic line-sorting test.
toolpath::Drawing RandomSegments(uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  toolpath::Drawing d;
  d.pageWidthMm = 190;
  d.pageHeightMm = 277;
  d.layers = {"random"};
  for (int i = 0; i < count; ++i) {
    glm::dvec2 a(u(rng) * 186 + 2, u(rng) * 273 + 2);
    double ang = u(rng) * 6.283185307, len = 1 + 2 * u(rng);
    d.Add(0, {a, a + len * glm::dvec2(std::cos(ang), std::sin(ang))}, 0.3f);
  }
  return d;
}

toolpath::Drawing Fig13Drawing() {
  scene::Scene scene = scene::LoadScene(std::string(PENRELIEF_SOURCE_DIR) + "/scenes/fig13.toml");
  scene::DrawingJob job = scene::BuildDrawingJob(scene);
  // Through the stroke dump, the interface between render and toolpath.
  return toolpath::ParseStrokesJson(lines::EncodeStrokesJson(job.drawing.visible), "fig13");
}

std::string Min(double seconds) {
  return Fixed(seconds / 60.0, 1);
}

// Adds the drawing's orders to `t` and its pen-up travel against the
// improvement's work bound to `budget`.
void OrderRows(const Options& opt, const std::string& name, const toolpath::Drawing& drawing,
               const machine::MachineProfile& m, Table& t, Table& budget) {
  const toolpath::TravelModel model = toolpath::TravelModel::From(m);
  std::vector<double> tFinal, tPlain;
  toolpath::ToolpathResult final, plain;
  toolpath::OrderStats input, greedy;
  for (int k = 0; k < opt.runs; ++k) {
    final = toolpath::BuildPenPlan(drawing, m, {}, k == 0);
    if (k == 0) input = final.stats.input, greedy = final.stats.greedy;
    tFinal.push_back(final.stats.optimizeSeconds);
    toolpath::ToolpathParams noJoins;
    noJoins.inkJoins = false;
    plain = toolpath::BuildPenPlan(drawing, m, noJoins, false);
    tPlain.push_back(plain.stats.optimizeSeconds);
  }
  // The vpype-like baseline: endpoints merged at 0.05 mm, no simplification,
  // then greedy nearest neighbour with reversal.
  const toolpath::Placement pl = toolpath::PlaceOnArea(drawing, m);
  const toolpath::Drawing placed = toolpath::ApplyPlacement(drawing, pl, m);
  double x = 0, y = 0;
  machine::MachineToArea(m, 0, 0, x, y);
  const glm::dvec2 home(x, y);
  std::vector<double> tBase;
  toolpath::PenPlan base;
  for (int k = 0; k < opt.runs; ++k) {
    Timer timer;
    base = toolpath::OrderGreedy(
        toolpath::SplitIntoPasses(toolpath::ChainLines(placed, 0.05, 0.0), m.penWidthMm), home,
        model, nullptr, 0.0);
    tBase.push_back(timer.Seconds());
  }
  const toolpath::PlanTotals bt = toolpath::Totals(base);
  const double baseSeconds = machine::EstimatePlotSeconds(toolpath::EmitGcode(base, m), m);

  const std::string segments = std::to_string(drawing.SegmentCount());
  auto row = [&](const std::string& label, const toolpath::OrderStats& s, const std::string& secs) {
    t.Add({name, segments, label, std::to_string(s.totals.penLifts),
           Fixed(s.totals.penUpMm / 1000, 2), Fixed(s.totals.penDownMm / 1000, 2),
           Min(s.plotSeconds), Fixed(s.plotSeconds / baseSeconds, 3), secs});
  };
  row("input order", input, "-");
  row("greedy nearest neighbour", greedy, "-");
  t.Add({name, segments, "linemerge + linesort (vpype-like)", std::to_string(bt.penLifts),
         Fixed(bt.penUpMm / 1000, 2), Fixed(bt.penDownMm / 1000, 2), Min(baseSeconds), "1.000",
         Fixed(Median(tBase), 3)});
  row("final, no ink joins", plain.stats.final, Fixed(Median(tPlain), 3));
  row("final", final.stats.final, Fixed(Median(tFinal), 3));

  // Pen-up travel against the improvement's work bound (no ink joins, so only the order changes).
  for (int passes : {0, 1, 2, 4, 8, 32}) {
    toolpath::ToolpathParams p;
    p.inkJoins = false;
    p.orderPasses = passes;
    toolpath::ToolpathResult r = toolpath::BuildPenPlan(drawing, m, p, false);
    budget.Add({name, std::to_string(passes),
                Fixed(r.stats.final.totals.penUpMm / greedy.totals.penUpMm, 3)});
  }
}

void SimplifyTable(const Options& opt, const toolpath::Drawing& drawing,
                   const machine::MachineProfile& m) {
  Table t({"tolerance mm", "segments", "G-code MB", "max deviation mm", "plot time min",
           "simplify ms"});
  for (double tol : {0.0, m.penWidthMm / 8, m.penWidthMm / 4, m.penWidthMm / 2}) {
    toolpath::ToolpathParams p;
    p.simplifyToleranceMm = tol;
    std::vector<double> secs;
    toolpath::ToolpathResult r;
    for (int k = 0; k < std::max(1, opt.runs / 2); ++k) {
      r = toolpath::BuildPenPlan(drawing, m, p, false);
      secs.push_back(r.stats.times.simplify);
    }
    t.Add({Fixed(tol, 4), std::to_string(r.stats.segmentsAfterSimplify),
           Fixed(r.stats.gcodeBytes / 1e6, 2), Fixed(r.stats.simplifyMaxDeviationMm, 4),
           Min(r.stats.final.plotSeconds), Fixed(1e3 * Median(secs), 1)});
  }
  Emit(opt, "toolpath_simplify", "Simplification, Figure 13 on " + m.name, t);
}

}  // namespace

void BenchToolpath(const Options& opt) {
  const machine::MachineProfile m = machine::LoadMachine(machine::DefaultMachinePath());
  Table order({"drawing", "segments", "order", "pen lifts", "pen-up m", "pen-down m",
               "plot time min", "vs baseline", "ordering s"});
  Table budget({"drawing", "order passes", "pen-up / greedy"});
  const toolpath::Drawing fig13 = Fig13Drawing();
  OrderRows(opt, "fig13", fig13, m, order, budget);
  OrderRows(opt, "random_10k", RandomSegments(1, 10000), m, order, budget);
  OrderRows(opt, "random_100k", RandomSegments(2, 100000), m, order, budget);
  Emit(opt, "toolpath_order",
       "Toolpath order on " + m.name + " (ordering s: median of " + std::to_string(opt.runs) +
           "; vs baseline: plot time over the vpype-like order's)",
       order);
  Emit(opt, "toolpath_budget",
       "Pen-up travel against the Or-opt + 2-opt work bound (toolpath --order-passes), no ink "
       "joins (over greedy's)",
       budget);
  EmitChart(opt, "toolpath_budget", "Pen-up travel against the improvement's work bound");
  SimplifyTable(opt, fig13, m);
}

}  // namespace penrelief::bench
