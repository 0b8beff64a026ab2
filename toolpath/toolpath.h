// From width-graded strokes to pen paths a plotter can draw: place the drawing
// on the machine's area, chain strokes that meet, simplify them, split strokes
// wider than the pen into passes, and order everything so the pen lifts and
// travels as little as the drawing allows. Each step is a pure function over
// plain values; BuildPenPlan runs them in order.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "machine/profile.h"
#include "toolpath/drawing.h"

namespace penrelief::toolpath {

// Knobs of the stage; a negative length means "derive it from the pen width".
struct ToolpathParams {
  double chainToleranceMm = 0.05;   // endpoints this close are one point (vpype's default)
  double minLengthMm = -1.0;        // chained lines shorter than this are dropped (default pen/4)
  double simplifyToleranceMm = -1;  // Douglas-Peucker tolerance (default pen/4)
  bool inkJoins = true;             // travel pen-down where the path stays inside drawn ink
  double maxJoinMm = 5.0;           // longest pen-down join considered
  double joinPxPerMm = 10.0;        // resolution of the ink coverage used to test joins
  // Work bound of the improvement step (Or-opt, 2-opt): at most this many looks
  // at each path, so one input always gives the same order on any machine.
  int orderPasses = 32;
  uint64_t seed = 1;  // the improvement step's move order, for determinism
  // The order of the pens by name (a scene's pens.order); empty or partial:
  // the rest light to dark (machine::PenOrder).
  std::vector<std::string> penOrder;
};

// Resolves the pen-relative defaults.
ToolpathParams ResolveParams(ToolpathParams p, double penWidthMm);

// The drawing scaled, turned and moved onto the machine's area (area mm: origin
// at the area's top-left, y down). Fitting scales widths with the geometry, as
// printing a page scaled to fit does.
struct Placement {
  double scale = 1.0;
  int rotationDeg = 0;
  glm::dvec2 offsetMm{0.0};  // where the drawing's page origin lands
};
Placement PlaceOnArea(const Drawing& drawing, const machine::MachineProfile& machine);
Drawing ApplyPlacement(const Drawing& drawing, const Placement& placement,
                       const machine::MachineProfile& machine);

// Every point of a placed drawing lies on the area (within rounding) and every
// width is finite and at most kMaxWidthMm; else a data Error naming the line.
constexpr double kMaxWidthMm = 50.0;
void CheckPlacedDrawing(const Drawing& placed, const machine::MachineProfile& machine);

// The work ChainLines did, counted: distance tests between line ends (while
// clustering them and indexing the large clusters) and ends weighed as the
// continuation of a chain. Near-linear: thousands of coincident ends cost a
// few each, not one per other end.
struct ChainWork {
  int64_t endComparisons = 0;
  int64_t candidates = 0;
};

// Joins lines whose endpoints lie within `tolerance` of each other into long
// polylines (reversing where needed; longest continuations first), then drops
// lines shorter than `minLength`. Widths travel with their segments.
Drawing ChainLines(const Drawing& drawing, double tolerance, double minLength,
                   int64_t* droppedLines = nullptr, ChainWork* work = nullptr);

// Douglas-Peucker on each line within `tolerance`, keeping every vertex where
// the width changes. `maxDeviationMm` gets the largest distance of a removed
// vertex from the simplified line.
Drawing SimplifyLines(const Drawing& drawing, double tolerance, double* maxDeviationMm = nullptr);

// A pen-down polyline in area mm.
struct PenPath {
  std::vector<glm::dvec2> pts;
  uint32_t line = 0;    // the line of the drawing it draws
  uint16_t layer = 0;   // the drawing's layer
  uint16_t passes = 1;  // passes of that line joined into this path
};

// Strokes no wider than the pen are one pass. A stroke of width W is drawn as
// n = ceil(W / pen) passes offset across it so the band is W wide; outer passes
// move in and end where the local width no longer needs them, and passes that
// run the whole stroke are joined back and forth into one path.
std::vector<PenPath> SplitIntoPasses(const Drawing& drawing, double penWidthMm,
                                     int64_t* passCount = nullptr);

// Where a pen of `penWidthMm` may travel pen-down without marking paper the
// plan leaves white: the ink the paths leave, on a raster over the area.
class InkCoverage {
 public:
  InkCoverage(const std::vector<PenPath>& paths, double penWidthMm, double areaWidthMm,
              double areaHeightMm, double pxPerMm);
  // True when the pen's disc (less half a pixel) stays on ink all along a -> b.
  bool Covers(glm::dvec2 a, glm::dvec2 b) const;
  // Whether the raster pixel holding the point (area mm) is inked.
  bool Inked(double x, double y) const;
  // Pixels tested while inking: in proportion to the segments' length times
  // the pen's width in pixels, never their bounding boxes' area.
  int64_t PixelTests() const { return pixelTests_; }

 private:
  int64_t pixelTests_ = 0;
  int w_ = 0, h_ = 0;
  double pxPerMm_ = 1.0, radiusMm_ = 0.0, penRadiusMm_ = 0.0;
  std::vector<uint8_t> ink_;
};

// The cost model the order optimizes: seconds to travel `d` mm pen-up with
// acceleration (trapezoid from rest to rest), and what a lift costs.
struct TravelModel {
  double travelMmS = 150.0;
  double drawMmS = 50.0;
  double accelMmS2 = 1000.0;
  double liftSeconds = 0.3;
  double TravelSeconds(double d) const;
  static TravelModel From(const machine::MachineProfile& m);
};

// The paths one pen draws: paths [first, first + count) of a plan.
struct PlanPart {
  int pen = 0;  // index into the machine's pens
  size_t first = 0, count = 0;
};

// An ordered plan: paths in drawing order; the pen lifts between consecutive
// paths (a join found by the optimizer is already merged into one path).
// With several parts the pen is changed between them, at the park position.
struct PenPlan {
  std::vector<PenPath> paths;
  glm::dvec2 homeMm{0.0};       // the machine origin in area mm: start and end
  glm::dvec2 parkMm{0.0};       // where pens are changed, area mm
  std::vector<PlanPart> parts;  // the pens in drawing order; empty: every path with pen 0
};

// Which pen draws each layer of a drawing (indices into machine.pens): the
// pen `layerPens` names for the layer; else the pen a layer label names
// ("2 blue" or "blue", as the SVGs penrelief writes label them); else pen 0.
// A mapped pen the profile lacks is a usage Error naming the layer and the
// profile's pens.
std::vector<int> PensForLayers(const Drawing& drawing, const machine::MachineProfile& machine,
                               const std::map<std::string, std::string>& layerPens);

// Greedy nearest neighbour with reversal over a grid of endpoints, merging a
// path into the previous one pen-down where `coverage` allows (null: never).
PenPlan OrderGreedy(std::vector<PenPath> paths, glm::dvec2 home, const TravelModel& model,
                    const InkCoverage* coverage, double maxJoinMm);
// Or-opt and 2-opt with reversal over the pen-up moves, to a local optimum or
// until `passes` looks per path are spent (then false); the same on any machine.
bool ImproveOrder(PenPlan& plan, const TravelModel& model, int passes, uint64_t seed);

// Totals of a plan: what the statistics report for each order.
struct PlanTotals {
  double penDownMm = 0, penUpMm = 0;
  int64_t penLifts = 0;
  int64_t points = 0;
};
PlanTotals Totals(const PenPlan& plan);
// The totals of one part: from home (the first part) or the park position,
// to the park position or home (the last part).
PlanTotals PartTotals(const PenPlan& plan, size_t part);

// GRBL G-code for the plan on `machine`: `G21 G90`, G0 travel, G1 drawing at
// the draw feed, pen moves each followed by a G4 dwell, home and M2 at the end;
// 3 decimals, the same bytes for the same plan. Every coordinate is checked
// against the drawable area first: a plan that would leave it is a data Error
// naming the point. On a profile with [[pens]] each part starts with the
// comment naming its pen (machine::PenLine), its paths at the pen's feed and
// dwells; between parts the pen, already up, goes to the park position and
// the job pauses with M0 for the change.
std::string EmitGcode(const PenPlan& plan, const machine::MachineProfile& machine);

// Pen-down polylines of a G-code program in area mm (the round trip of
// EmitGcode for this machine's pen commands).
std::vector<std::vector<glm::dvec2>> PenDownPolylines(const std::string& gcode,
                                                      const machine::MachineProfile& machine);

// The plan as SVG on the area: one layer for the pen, optionally one of pen-up moves.
std::string EncodePlanSvg(const PenPlan& plan, const machine::MachineProfile& machine,
                          bool travelLayer);

// One order's figures in the statistics.
struct OrderStats {
  PlanTotals totals;
  double plotSeconds = 0;
};
// One pen's part of the final plan: its totals and its share of the plot
// time (from the line that starts it to the one that starts the next part,
// so a pen change's time counts to the pen that follows it).
struct PenStats {
  int pen = 0;
  PlanTotals totals;
  int64_t passes = 0;
  double plotSeconds = 0;
};
struct ToolpathStats {
  int64_t inputLines = 0, inputSegments = 0;
  int64_t chainedLines = 0, droppedLines = 0;
  int64_t segmentsBeforeSimplify = 0, segmentsAfterSimplify = 0;
  double simplifyMaxDeviationMm = 0;
  int64_t passes = 0;
  int64_t inkJoins = 0;
  bool improveConverged = true;  // false: orderPasses stopped Or-opt/2-opt before a local optimum
  double placementScale = 1.0;
  OrderStats input, greedy, final;
  double optimizeSeconds = 0;  // wall time of ordering (greedy + improvement)
  std::vector<PenStats> pens;  // per part of the final plan, in drawing order
  int64_t penChanges = 0;
  int64_t gcodeBytes = 0;
  // Wall time of each step (the baselines' estimates are not counted).
  struct Times {
    double place = 0, chain = 0, simplify = 0, passes = 0, coverage = 0, greedy = 0, improve = 0,
           emit = 0, estimate = 0;
  } times;
};

struct ToolpathResult {
  PenPlan plan;
  std::string gcode;
  ToolpathStats stats;
};
// Runs every step; `withBaselines` also estimates the input and greedy
// orders. `layerPen` gives each layer's pen (PensForLayers; empty: pen 0):
// each pen's lines are split into passes of its width and ordered on their
// own, and the pens follow one another in machine::PenOrder.
ToolpathResult BuildPenPlan(const Drawing& drawing, const machine::MachineProfile& machine,
                            const ToolpathParams& params, bool withBaselines = true,
                            const std::vector<int>& layerPen = {});

}  // namespace penrelief::toolpath
