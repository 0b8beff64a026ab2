#include "toolpath/toolpath.h"

#include <algorithm>
#include <memory>

#include "core/timer.h"
#include "machine/estimate.h"

namespace penrelief::toolpath {

namespace {

OrderStats Measure(const PenPlan& plan, const machine::MachineProfile& m, std::string* gcodeOut) {
  OrderStats s;
  s.totals = Totals(plan);
  std::string gcode = EmitGcode(plan, m);
  s.plotSeconds = machine::EstimatePlotSeconds(gcode, m);
  if (gcodeOut) *gcodeOut = std::move(gcode);
  return s;
}

glm::dvec2 HomeInArea(const machine::MachineProfile& m) {
  double ax, ay;
  machine::MachineToArea(m, 0.0, 0.0, ax, ay);
  return {ax, ay};
}

}  // namespace

ToolpathResult BuildPenPlan(const Drawing& drawing, const machine::MachineProfile& m,
                            const ToolpathParams& rawParams, bool withBaselines) {
  const ToolpathParams params = ResolveParams(rawParams, m.penWidthMm);
  ToolpathResult r;
  ToolpathStats& st = r.stats;
  ToolpathStats::Times& times = st.times;
  st.inputLines = static_cast<int64_t>(drawing.lines.size());
  st.inputSegments = static_cast<int64_t>(drawing.SegmentCount());
  const glm::dvec2 home = HomeInArea(m);
  const TravelModel model = TravelModel::From(m);

  Timer timer;
  Drawing placed;
  if (drawing.lines.empty()) {
    placed = drawing;
  } else {
    const Placement pl = PlaceOnArea(drawing, m);
    st.placementScale = pl.scale;
    placed = ApplyPlacement(drawing, pl, m);
  }
  CheckPlacedDrawing(placed, m);
  times.place = timer.Lap();
  const Drawing chained =
      ChainLines(placed, params.chainToleranceMm, params.minLengthMm, &st.droppedLines);
  st.chainedLines = static_cast<int64_t>(chained.lines.size());
  st.segmentsBeforeSimplify = static_cast<int64_t>(chained.SegmentCount());
  times.chain = timer.Lap();
  const Drawing simple =
      SimplifyLines(chained, params.simplifyToleranceMm, &st.simplifyMaxDeviationMm);
  st.segmentsAfterSimplify = static_cast<int64_t>(simple.SegmentCount());
  times.simplify = timer.Lap();
  std::vector<PenPath> paths = SplitIntoPasses(simple, m.penWidthMm, &st.passes);
  times.passes = timer.Lap();

  if (withBaselines) {
    // The input as given: its lines in their order, each split into passes.
    PenPlan inputOrder;
    inputOrder.homeMm = home;
    inputOrder.paths = SplitIntoPasses(placed, m.penWidthMm);
    st.input = Measure(inputOrder, m, nullptr);
    st.greedy = Measure(OrderGreedy(paths, home, model, nullptr, 0.0), m, nullptr);
    timer.Lap();
  }
  std::unique_ptr<InkCoverage> coverage;
  if (params.inkJoins && !paths.empty())
    coverage = std::make_unique<InkCoverage>(paths, m.penWidthMm, m.areaWidthMm, m.areaHeightMm,
                                             params.joinPxPerMm);
  times.coverage = timer.Lap();
  const size_t pathCount = paths.size();
  r.plan = OrderGreedy(std::move(paths), home, model, coverage.get(), params.maxJoinMm);
  st.inkJoins = static_cast<int64_t>(pathCount - r.plan.paths.size());
  times.greedy = timer.Lap();
  st.improveConverged = ImproveOrder(r.plan, model, params.orderPasses, params.seed);
  times.improve = timer.Lap();
  st.optimizeSeconds = times.coverage + times.greedy + times.improve;
  st.final.totals = Totals(r.plan);
  r.gcode = EmitGcode(r.plan, m);
  times.emit = timer.Lap();
  st.final.plotSeconds = machine::EstimatePlotSeconds(r.gcode, m);
  times.estimate = timer.Lap();
  st.gcodeBytes = static_cast<int64_t>(r.gcode.size());
  return r;
}

}  // namespace penrelief::toolpath
