#include "toolpath/toolpath.h"

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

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

glm::dvec2 AreaPoint(const machine::MachineProfile& m, double mx, double my) {
  double ax, ay;
  machine::MachineToArea(m, mx, my, ax, ay);
  return {ax, ay};
}

// The pen that draws line `l`: its layer's, or pen 0.
int PenOf(const Drawing::Line& l, const std::vector<int>& layerPen) {
  return l.layer < layerPen.size() ? layerPen[l.layer] : 0;
}

// The lines of `d` that pen `pen` draws.
Drawing LinesOfPen(const Drawing& d, const std::vector<int>& layerPen, int pen) {
  Drawing out;
  out.pageWidthMm = d.pageWidthMm;
  out.pageHeightMm = d.pageHeightMm;
  out.layers = d.layers;
  for (const Drawing::Line& l : d.lines) {
    if (PenOf(l, layerPen) != pen) continue;
    Drawing::Line copy = l;
    copy.first = static_cast<uint32_t>(out.pts.size());
    out.lines.push_back(copy);
    out.pts.insert(out.pts.end(), d.pts.begin() + l.first, d.pts.begin() + l.first + l.count);
    out.widthMm.insert(out.widthMm.end(), d.widthMm.begin() + l.first,
                       d.widthMm.begin() + l.first + l.count);
  }
  return out;
}

// Appends one pen's ordered paths to `plan` as its next part.
void AppendPart(PenPlan& plan, int pen, PenPlan&& part) {
  PlanPart p{pen, plan.paths.size(), part.paths.size()};
  for (PenPath& path : part.paths) plan.paths.push_back(std::move(path));
  plan.parts.push_back(p);
}

// The input order and the greedy order of every pen's paths, for the statistics.
void MeasureBaselines(const std::vector<Drawing>& placedByPen,
                      const std::vector<std::vector<PenPath>>& pathsByPen,
                      const std::vector<int>& order, const PenPlan& frame,
                      const machine::MachineProfile& m, ToolpathStats& st) {
  PenPlan input = frame, greedy = frame;
  for (size_t k = 0; k < order.size(); ++k) {
    const machine::MachineProfile pm = machine::ForPen(m, static_cast<size_t>(order[k]));
    PenPlan in;
    in.paths = SplitIntoPasses(placedByPen[k], pm.penWidthMm);
    AppendPart(input, order[k], std::move(in));
    AppendPart(greedy, order[k],
               OrderGreedy(pathsByPen[k], k == 0 ? frame.homeMm : frame.parkMm,
                           TravelModel::From(pm), nullptr, 0.0));
  }
  st.input = Measure(input, m, nullptr);
  st.greedy = Measure(greedy, m, nullptr);
}

// The job's plot time and each part's share of it (the firmware's clock from
// the line that starts it, its pen line, to the one that starts the next),
// from one run of the firmware model.
void PlotSeconds(const std::string& gcode, const machine::MachineProfile& m, ToolpathStats& st) {
  std::vector<PenStats>& pens = st.pens;
  std::vector<size_t> starts;
  size_t lines = 0;
  for (size_t pos = 0; pens.size() > 1 && pos < gcode.size(); ++lines) {
    if (gcode.compare(pos, 16, "; penrelief pen ") == 0) starts.push_back(lines);
    pos = gcode.find('\n', pos);
    pos = pos == std::string::npos ? gcode.size() : pos + 1;
  }
  std::vector<double> done(pens.size() > 1 && starts.size() == pens.size() ? lines : 0, 0.0);
  st.final.plotSeconds = machine::EstimatePlotSeconds(gcode, m, done.data(), done.size());
  pens[0].plotSeconds = st.final.plotSeconds;
  if (done.empty()) return;
  for (size_t k = 0; k < pens.size(); ++k) {
    const double from = k == 0 ? 0.0 : done[starts[k] - 1];
    const double to = k + 1 < pens.size() ? done[starts[k + 1] - 1] : st.final.plotSeconds;
    pens[k].plotSeconds = to - from;
  }
}

// The pens the layers use, in drawing order (pen 0 for an empty drawing).
std::vector<int> PensInDrawingOrder(const Drawing& drawing, const std::vector<int>& layerPen) {
  std::vector<int> used;
  for (const Drawing::Line& l : drawing.lines) {
    const int p = PenOf(l, layerPen);
    if (std::find(used.begin(), used.end(), p) == used.end()) used.push_back(p);
  }
  if (used.empty()) used.push_back(0);
  return used;
}

// The drawing placed on the machine's area, and checked there.
Drawing PlaceDrawing(const Drawing& drawing, const machine::MachineProfile& m, ToolpathStats& st) {
  Drawing placed;
  if (drawing.lines.empty()) {
    placed = drawing;
  } else {
    const Placement pl = PlaceOnArea(drawing, m);
    st.placementScale = pl.scale;
    placed = ApplyPlacement(drawing, pl, m);
  }
  CheckPlacedDrawing(placed, m);
  return placed;
}

// One pen's placed lines chained, simplified and split into passes of its width.
std::vector<PenPath> PenPaths(const Drawing& placedPen, const machine::MachineProfile& pm,
                              const ToolpathParams& params, PenStats& ps, ToolpathStats& st,
                              Timer& timer) {
  ToolpathStats::Times& times = st.times;
  const Drawing chained =
      ChainLines(placedPen, params.chainToleranceMm, params.minLengthMm, &st.droppedLines);
  st.chainedLines += static_cast<int64_t>(chained.lines.size());
  st.segmentsBeforeSimplify += static_cast<int64_t>(chained.SegmentCount());
  times.chain += timer.Lap();
  double deviation = 0;
  const Drawing simple = SimplifyLines(chained, params.simplifyToleranceMm, &deviation);
  st.simplifyMaxDeviationMm = std::max(st.simplifyMaxDeviationMm, deviation);
  st.segmentsAfterSimplify += static_cast<int64_t>(simple.SegmentCount());
  times.simplify += timer.Lap();
  std::vector<PenPath> paths = SplitIntoPasses(simple, pm.penWidthMm, &ps.passes);
  st.passes += ps.passes;
  times.passes += timer.Lap();
  return paths;
}

// One pen's paths in drawing order from `start`: greedy with ink joins, then improved
// as a job of its own (the work bound is per path).
PenPlan OrderPen(std::vector<PenPath>&& paths, glm::dvec2 start, const machine::MachineProfile& m,
                 const machine::MachineProfile& pm, const ToolpathParams& params, ToolpathStats& st,
                 Timer& timer) {
  ToolpathStats::Times& times = st.times;
  const TravelModel model = TravelModel::From(pm);
  std::unique_ptr<InkCoverage> coverage;
  if (params.inkJoins && !paths.empty())
    coverage = std::make_unique<InkCoverage>(paths, pm.penWidthMm, m.areaWidthMm, m.areaHeightMm,
                                             params.joinPxPerMm);
  times.coverage += timer.Lap();
  const size_t pathCount = paths.size();
  PenPlan part = OrderGreedy(std::move(paths), start, model, coverage.get(), params.maxJoinMm);
  st.inkJoins += static_cast<int64_t>(pathCount - part.paths.size());
  times.greedy += timer.Lap();
  st.improveConverged &= ImproveOrder(part, model, params.orderPasses, params.seed);
  times.improve += timer.Lap();
  return part;
}

// The plan's totals, its G-code, and the job's and each pen's plot time.
void EmitAndEstimate(const machine::MachineProfile& m, ToolpathResult& r, Timer& timer) {
  ToolpathStats& st = r.stats;
  const PenPlan& plan = r.plan;
  st.optimizeSeconds = st.times.coverage + st.times.greedy + st.times.improve;
  st.final.totals = Totals(plan);
  for (size_t k = 0; k < st.pens.size(); ++k) st.pens[k].totals = PartTotals(plan, k);
  st.penChanges = static_cast<int64_t>(plan.parts.size()) - 1;
  r.gcode = EmitGcode(plan, m);
  st.times.emit = timer.Lap();
  PlotSeconds(r.gcode, m, st);
  st.times.estimate = timer.Lap();
  st.gcodeBytes = static_cast<int64_t>(r.gcode.size());
}

}  // namespace

// Steps: the pens in order, placement, each pen's paths, the baselines, each pen's
// order, then G-code and estimates.
ToolpathResult BuildPenPlan(const Drawing& drawing, const machine::MachineProfile& m,
                            const ToolpathParams& rawParams, bool withBaselines,
                            const std::vector<int>& layerPen) {
  ToolpathResult r;
  ToolpathStats& st = r.stats;
  st.inputLines = static_cast<int64_t>(drawing.lines.size());
  st.inputSegments = static_cast<int64_t>(drawing.SegmentCount());
  PenPlan& plan = r.plan;
  plan.homeMm = AreaPoint(m, 0.0, 0.0);
  plan.parkMm = AreaPoint(m, m.parkXMm, m.parkYMm);
  const std::vector<int> order =
      machine::PenOrder(m, PensInDrawingOrder(drawing, layerPen), rawParams.penOrder);

  Timer timer;
  const Drawing placed = PlaceDrawing(drawing, m, st);
  st.times.place = timer.Lap();
  std::vector<Drawing> placedByPen;
  std::vector<std::vector<PenPath>> pathsByPen;
  for (int pen : order) {
    const machine::MachineProfile pm = machine::ForPen(m, static_cast<size_t>(pen));
    const ToolpathParams params = ResolveParams(rawParams, pm.penWidthMm);
    placedByPen.push_back(order.size() == 1 ? placed : LinesOfPen(placed, layerPen, pen));
    PenStats ps;
    ps.pen = pen;
    pathsByPen.push_back(PenPaths(placedByPen.back(), pm, params, ps, st, timer));
    st.pens.push_back(ps);
  }
  if (withBaselines) {
    MeasureBaselines(placedByPen, pathsByPen, order, plan, m, st);
    timer.Lap();
  }
  for (size_t k = 0; k < order.size(); ++k) {
    const machine::MachineProfile pm = machine::ForPen(m, static_cast<size_t>(order[k]));
    const ToolpathParams params = ResolveParams(rawParams, pm.penWidthMm);
    PenPlan part = OrderPen(std::move(pathsByPen[k]), k == 0 ? plan.homeMm : plan.parkMm, m, pm,
                            params, st, timer);
    AppendPart(plan, order[k], std::move(part));
  }
  EmitAndEstimate(m, r, timer);
  return r;
}

}  // namespace penrelief::toolpath
