#include "render/terrain/terrain.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <unordered_map>

#include "core/error.h"
#include "core/format.h"
#include "core/timer.h"
#include "render/terrain/graded_grid.h"

namespace penrelief::terrain {
namespace {

std::string Metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

std::string Percent(double f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", 100.0 * f);
  return buf;
}

// Distinct spacings among a grid's columns and rows.
int LevelsUsed(const ControlGrid& g) {
  if (!g.Graded()) return 1;
  std::vector<double> steps;
  for (int i = 1; i < g.nx; ++i) steps.push_back(g.xs[i] - g.xs[i - 1]);
  for (int j = 1; j < g.ny; ++j) steps.push_back(g.ys[j] - g.ys[j - 1]);
  int levels = 0;
  for (double h = g.spacing; h <= *std::max_element(steps.begin(), steps.end()) * 1.0001; h *= 2)
    levels += std::any_of(steps.begin(), steps.end(),
                          [&](double s) { return std::abs(s - h) < 1e-6 * h; });
  return levels;
}

// Whether a void's nodes cover more ground than `maxFilled` nodes at the
// grid's finest spacing (for a uniform grid: more than that many nodes).
bool TooLarge(const ControlGrid& g, const std::vector<size_t>& members, int maxFilled) {
  if (!g.Graded()) return members.size() > static_cast<size_t>(maxFilled);
  double area = 0.0;
  for (size_t k : members)
    area += g.CellArea(static_cast<int>(k % static_cast<size_t>(g.nx)),
                       static_cast<int>(k / static_cast<size_t>(g.nx)));
  return area > maxFilled * g.spacing * g.spacing;
}

// Classifies void nodes: 4-connected components of voids that touch the
// grid's edge, or that cover more than `maxFilled` nodes, are outside the surface.
void MarkOutside(TerrainModel& model, int maxFilled) {
  const ControlGrid& g = model.grid;
  const int nx = g.nx, ny = g.ny;
  model.outside.assign(g.z.size(), 0);
  BigVector<uint8_t> seen(g.z.size(), 0);
  std::vector<size_t> stack, members;
  for (size_t start = 0; start < g.z.size(); ++start) {
    if (!std::isnan(g.z[start]) || seen[start]) continue;
    members.clear();
    stack.assign(1, start);
    seen[start] = 1;
    bool touchesEdge = false;
    while (!stack.empty()) {
      size_t k = stack.back();
      stack.pop_back();
      members.push_back(k);
      int i = static_cast<int>(k % static_cast<size_t>(nx)),
          j = static_cast<int>(k / static_cast<size_t>(nx));
      if (i == 0 || j == 0 || i == nx - 1 || j == ny - 1) touchesEdge = true;
      auto visit = [&](int a, int b) {
        if (a < 0 || b < 0 || a >= nx || b >= ny) return;
        size_t q = static_cast<size_t>(b) * nx + a;
        if (std::isnan(g.z[q]) && !seen[q]) {
          seen[q] = 1;
          stack.push_back(q);
        }
      };
      visit(i - 1, j);
      visit(i + 1, j);
      visit(i, j - 1);
      visit(i, j + 1);
    }
    if (touchesEdge || TooLarge(g, members, maxFilled)) {
      for (size_t k : members) model.outside[k] = 1;
      model.outsideNodes += members.size();
    } else {
      model.interiorVoidNodes += members.size();
    }
  }
}

}  // namespace

GridSpan ChooseGridSpan(const Box2& boxCrs, const Box2& footprintBox, const GridParams& params) {
  GridSpan span;
  for (double h = params.spacingM;; h *= 2.0) {
    // Nodes must have data around them: stay inside the footprint box.
    const Box2& inside = footprintBox;
    double x0 = std::max(std::floor(boxCrs.min.x / h), std::ceil(inside.min.x / h));
    double x1 = std::min(std::ceil(boxCrs.max.x / h), std::floor(inside.max.x / h));
    double y0 = std::max(std::floor(boxCrs.min.y / h), std::ceil(inside.min.y / h));
    double y1 = std::min(std::ceil(boxCrs.max.y / h), std::floor(inside.max.y / h));
    double nx = x1 - x0 + 1, ny = y1 - y0 + 1;
    if (h == params.spacingM && !(nx >= 4 && ny >= 4))
      ThrowUsage("the control grid would be " + std::to_string(std::max(0, static_cast<int>(nx))) +
                 " x " + std::to_string(std::max(0, static_cast<int>(ny))) +
                 " nodes at grid.spacing_m = " + FormatNumber(h) +
                 "; at least 4 x 4 are needed (a smaller spacing or a larger extent)");
    if (h == params.spacingM && nx * ny > params.maxNodes) span.nodesAsked = nx * ny;
    if (nx * ny <= params.maxNodes) {
      span.origin = {x0 * h, y0 * h};
      span.nx = static_cast<int>(nx);
      span.ny = static_cast<int>(ny);
      span.spacing = h;
      return span;
    }
    // Twice the spacing would leave fewer than 4 nodes on a side.
    if (nx < 8 || ny < 8)
      ThrowUsage("the control grid would be " + Metres(nx) + " x " + Metres(ny) + " nodes at " +
                 FormatNumber(h) + " m spacing, more than grid.max_nodes = " +
                 std::to_string(params.maxNodes) + "; raise grid.max_nodes or set grid.extent");
  }
}

std::optional<glm::dvec2> ParamsAtXY(const BSplineSurface& surface, glm::dvec2 xy) {
  auto solve = [](int count, double target, auto coord) -> std::optional<double> {
    double lo = 0.0, hi = count - 3;
    if (target < coord(lo) || target > coord(hi)) return std::nullopt;
    for (int it = 0; it < 60; ++it) {
      double mid = 0.5 * (lo + hi);
      (coord(mid) < target ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  const ControlNet& net = surface.net();
  auto xOf = [&](double u) {
    SpanBasis b = CubicBasis(net.nx(), u);
    double x = 0;
    for (int a = 0; a < 4; ++a) x += b.n[a] * net.xs[b.span + a];
    return x;
  };
  auto yOf = [&](double v) {
    SpanBasis b = CubicBasis(net.ny(), v);
    double y = 0;
    for (int a = 0; a < 4; ++a) y += b.n[a] * net.ys[b.span + a];
    return y;
  };
  std::optional<double> u = solve(net.nx(), xy.x, xOf);
  std::optional<double> v = solve(net.ny(), xy.y, yOf);
  if (!u || !v) return std::nullopt;
  return glm::dvec2(*u, *v);
}

namespace {

// Refuses a viewpoint off the DEM that is not above all of it, or one below the DEM under it.
void CheckViewpointOnDem(const Dem& dem, const Camera& camera) {
  const DemInfo& info = dem.info();
  const ViewParams& view = camera.params();
  const double ve = view.verticalExaggeration;
  const glm::dvec2 eyeCrs(view.eastingM, view.northingM);
  if (!PointInPolygon(info.footprint, eyeCrs) && view.elevationM <= info.zMaxM * ve)
    ThrowData(info.path + ": the viewpoint (" + Metres(eyeCrs.x) + " E, " + Metres(eyeCrs.y) +
              " N) is outside the DEM, which covers " + Metres(info.footprintBox.min.x) + " to " +
              Metres(info.footprintBox.max.x) + " E, " + Metres(info.footprintBox.min.y) + " to " +
              Metres(info.footprintBox.max.y) + " N in " + info.crsName +
              ", and not above its highest point (" + Metres(info.zMaxM * ve) +
              " m at vertical exaggeration " + FormatNumber(ve) +
              "); move it or raise view.elevation_m");

  // A first check on the DEM itself, before any work; the modelled surface is checked later.
  if (std::optional<double> z = dem.ElevationAt(eyeCrs); z && view.elevationM <= *z * ve)
    ThrowData(info.path + ": the viewpoint elevation " + Metres(view.elevationM) +
              " m is below the terrain surface there (" + Metres(*z * ve) +
              " m at vertical exaggeration " + FormatNumber(ve) + ")");
}

// The CRS box around a view region, grid.margin_cells control cells wider on each side.
Box2 RegionCrop(const ViewRegion& region, glm::dvec2 origin, const GridParams& params) {
  double margin = params.marginCells * params.spacingM;
  return {region.box.min + origin - margin, region.box.max + origin + margin};
}

// The view's frustum within the elevation slab [zLo, zHi] (true metres), clipped to the DEM.
ViewRegion RegionInSlab(const Camera& camera, const DemInfo& info, double zLo, double zHi) {
  const double ve = camera.params().verticalExaggeration;
  const glm::dvec2 origin = camera.originXY();
  Box2 footprintWorld{info.footprintBox.min - origin, info.footprintBox.max - origin};
  return ComputeViewRegion(camera, zLo * ve, zHi * ve, footprintWorld);
}

// Sets model.region (the frustum within the DEM's elevation slab) and returns the CRS
// box to resample: grid.extent, or the region widened; nullopt when the view sees no terrain.
std::optional<Box2> ChooseCrop(const Camera& camera, const DemInfo& info, const GridParams& params,
                               TerrainModel& model) {
  model.region = RegionInSlab(camera, info, info.zMinM, info.zMaxM);
  if (params.extentCrs) {
    Box2 cropCrs = *params.extentCrs;
    if (cropCrs.Intersect(info.footprintBox).Empty())
      ThrowUsage("grid.extent does not overlap the DEM " + info.path);
    return cropCrs;
  }
  if (model.region.Empty()) {
    model.warnings.push_back("the view sees no terrain; the drawing is empty");
    return std::nullopt;
  }
  return RegionCrop(model.region, camera.originXY(), params);
}

// The node budget's warning: the nodes the view asked for at grid.spacing_m,
// and the grid drawn instead (`drawnAt`: "at 100" or "with a finest spacing of 100").
std::string BudgetWarning(double nodesAsked, const GridParams& params, const std::string& drawnAt,
                          const TerrainModel& model, const std::string& path) {
  return "the view needs " + Metres(nodesAsked) +
         " control nodes at grid.spacing_m = " + FormatNumber(params.spacingM) +
         ", more than grid.max_nodes = " + std::to_string(params.maxNodes) + "; drawn " + drawnAt +
         " m (" + std::to_string(model.grid.nx) + " x " + std::to_string(model.grid.ny) +
         " nodes) from " + model.levelReads[0].level + " of " + path;
}

// Reads model.grid over `crop`: one uniform spacing (grid.levels = 1) or graded
// by distance from the eye (graded_grid.h). Returns the node budget's warning, if any.
std::string ReadGrid(const Dem& dem, const Camera& camera, const GridParams& params,
                     const Box2& crop, TerrainModel& model) {
  const DemInfo& info = dem.info();
  model.levelReads.clear();
  std::string budget;
  if (params.levels <= 1) {
    GridSpan span = ChooseGridSpan(crop, info.footprintBox, params);
    model.levelReads.emplace_back();
    model.grid = dem.Resample(span.origin, span.nx, span.ny, span.spacing, &model.levelReads[0]);
    model.levelsUsed = 1;
    model.nodePx = 0.0;
    if (span.nodesAsked > 0)
      budget = BudgetWarning(span.nodesAsked, params, "at " + FormatNumber(span.spacing), model,
                             info.path);
  } else {
    // Never finer than half the data's resolution: more nodes would only interpolate it.
    double finest = params.spacingM;
    while (finest < 0.5 * info.resolutionM) finest *= 2.0;
    const GradingRule asked = GradingFor(camera, finest, params.levels, params.nodePx,
                                         info.zMaxM * camera.params().verticalExaggeration);
    const GradedSpan span = ChooseGradedSpan(crop, info.footprintBox, asked, params.maxNodes);
    model.grid = ResampleGraded(dem, span, info.footprintBox, model.levelReads);
    model.levelsUsed = LevelsUsed(model.grid);
    model.nodePx = span.rule.nodePx;
    if (span.rule.finestM > finest)
      budget = BudgetWarning(span.nodesAsked, params,
                             "with a finest spacing of " + FormatNumber(span.rule.finestM), model,
                             info.path);
  }
  model.read = model.levelReads.front();
  return budget;
}

// Resamples the DEM into model.grid over `cropCrs`. A large raster's elevation range
// is sampled; when the grid reaches beyond it, the view may need more ground: widen
// the slab and resample once. Returns the node budget's warning, if any.
std::string ResampleGrid(const Dem& dem, const Camera& camera, const GridParams& params,
                         const Box2& cropCrs, TerrainModel& model) {
  const DemInfo& info = dem.info();
  std::string budget = ReadGrid(dem, camera, params, cropCrs, model);
  if (!info.zRangeApproximate || params.extentCrs) return budget;
  double lo = info.zMinM, hi = info.zMaxM;
  for (double z : model.grid.z)
    if (std::isfinite(z)) lo = std::min(lo, z), hi = std::max(hi, z);
  if (lo >= info.zMinM && hi <= info.zMaxM) return budget;
  model.region = RegionInSlab(camera, info, lo, hi);
  const Box2 wider = RegionCrop(model.region, camera.originXY(), params);
  if (wider.min == cropCrs.min && wider.max == cropCrs.max) return budget;
  return ReadGrid(dem, camera, params, wider, model);
}

// Passes on every level read's warnings, and the node budget's.
void WarnAboutRead(const std::string& budget, TerrainModel& model) {
  for (const ReadReport& r : model.levelReads)
    model.warnings.insert(model.warnings.end(), r.warnings.begin(), r.warnings.end());
  if (!budget.empty()) model.warnings.push_back(budget);
}

// A side is at the raster's edge when the next node out would leave its footprint box.
void MarkDataEdges(const Box2& fb, TerrainModel& model) {
  const ControlGrid& g = model.grid;
  const bool west = g.NodeX(0) - (g.NodeX(1) - g.NodeX(0)) < fb.min.x;
  const bool east = g.NodeX(g.nx - 1) + (g.NodeX(g.nx - 1) - g.NodeX(g.nx - 2)) > fb.max.x;
  const bool south = g.NodeY(0) - (g.NodeY(1) - g.NodeY(0)) < fb.min.y;
  const bool north = g.NodeY(g.ny - 1) + (g.NodeY(g.ny - 1) - g.NodeY(g.ny - 2)) > fb.max.y;
  model.sideAtDataEdge = {west, east, south, north};
}

// Voids: refuses an all-void grid or a view more void than grid.max_void_fraction,
// then fills the interior voids by membrane interpolation.
void CheckAndFillVoids(const DemInfo& info, glm::dvec2 origin, const GridParams& params,
                       TerrainModel& model) {
  size_t inView = 0, voidInView = 0, voidTotal = 0;
  for (int j = 0; j < model.grid.ny; ++j) {
    const std::vector<double> hullRow =
        RowCrossings(model.region.hull, (model.grid.NodeXY(0, j) - origin).y);
    for (int i = 0; i < model.grid.nx; ++i) {
      bool isVoid = std::isnan(model.grid.at(i, j));
      voidTotal += isVoid;
      glm::dvec2 w = model.grid.NodeXY(i, j) - origin;
      if (model.region.Empty() || InsideRow(hullRow, w.x)) {
        ++inView;
        voidInView += isVoid;
      }
    }
  }
  model.voidFractionInView = inView ? static_cast<double>(voidInView) / inView : 0.0;
  if (voidTotal == model.grid.z.size())
    ThrowData(info.path + ": no elevation data in the area the view needs (every node is void)");
  if (model.voidFractionInView > params.maxVoidFraction)
    ThrowData(info.path + ": the visible area is " + Percent(model.voidFractionInView) +
              " void (nodata), more than grid.max_void_fraction allows");
  MarkOutside(model, params.maxFilledVoidNodes);
  model.voids = FillVoids(model.grid, model.outside);
  if (model.interiorVoidNodes > 0)
    model.warnings.push_back(
        info.path + ": filled " + std::to_string(model.interiorVoidNodes) +
        " interior void nodes (" +
        Percent(static_cast<double>(model.interiorVoidNodes) / model.voids.totalNodes) +
        " of the control grid) by membrane interpolation");
}

// The largest step from node (i, j) to its neighbours along either axis.
double LocalStep(const ControlGrid& g, int i, int j) {
  double s = 0.0;
  if (i > 0) s = std::max(s, g.NodeX(i) - g.NodeX(i - 1));
  if (i + 1 < g.nx) s = std::max(s, g.NodeX(i + 1) - g.NodeX(i));
  if (j > 0) s = std::max(s, g.NodeY(j) - g.NodeY(j - 1));
  if (j + 1 < g.ny) s = std::max(s, g.NodeY(j + 1) - g.NodeY(j));
  return s;
}

// Nodes beyond the raster's outline (the corners of a reprojected raster) are where
// the data ends, not nodata in the file: warns only about the outside nodes within it
// by more than their own step (a graded node's heights come from a lattice that coarse).
void WarnAboutNodataOutside(const DemInfo& info, const GridParams& params, TerrainModel& model) {
  const ControlGrid& g = model.grid;
  size_t nodataOutside = 0;
  for (int j = 0; j < g.ny && model.outsideNodes > 0; ++j) {
    const std::vector<double> footprintRow = RowCrossings(info.footprint, g.NodeY(j));
    // The rows one step above and below: a few distinct steps per row.
    std::unordered_map<double, std::vector<double>> crossingsAt;
    for (int i = 0; i < g.nx; ++i) {
      if (!model.outside[static_cast<size_t>(j) * g.nx + i] || !InsideRow(footprintRow, g.NodeX(i)))
        continue;
      const glm::dvec2 p = g.NodeXY(i, j);
      const double s = LocalStep(g, i, j);
      bool within = InsideRow(footprintRow, p.x - s) && InsideRow(footprintRow, p.x + s);
      for (double y : {p.y - s, p.y + s}) {
        auto it = crossingsAt.find(y);
        if (it == crossingsAt.end())
          it = crossingsAt.emplace(y, RowCrossings(info.footprint, y)).first;
        within = within && InsideRow(it->second, p.x);
      }
      nodataOutside += within;
    }
  }
  if (nodataOutside > 0)
    model.warnings.push_back(
        info.path + ": " + std::to_string(nodataOutside) + " void nodes (" +
        Percent(static_cast<double>(nodataOutside) / model.voids.totalNodes) +
        " of the control grid) touch the edge of the data or form voids larger than " +
        std::to_string(params.maxFilledVoidNodes) +
        " nodes; the surface ends there (set dem.nodata if the file's nodata is wrong)");
}

// The viewpoint must be above the modelled surface (or the DEM, off the grid);
// records the ground under it.
void CheckEyeAboveSurface(const Dem& dem, const Camera& camera, TerrainModel& model) {
  const ViewParams& view = camera.params();
  const double ve = view.verticalExaggeration;
  glm::dvec3 eye = camera.eye();
  std::optional<glm::dvec2> uv = ParamsAtXY(*model.surface, {eye.x, eye.y});
  std::optional<double> ground;
  if (uv) {
    ground = model.surface->Position(uv->x, uv->y).z;
  } else if (std::optional<double> z = dem.ElevationAt({view.eastingM, view.northingM})) {
    ground = *z * ve;
  }
  if (!ground) return;
  model.groundUnderEyeM = *ground;
  if (eye.z <= *ground)
    ThrowData(dem.info().path + ": the viewpoint elevation " + Metres(eye.z) +
              " m is below the terrain surface there (" + Metres(*ground) +
              " m at vertical exaggeration " + FormatNumber(ve) + ")");
}

}  // namespace

// The model in stages: viewpoint checks, the crop, the resampled grid, its voids, the
// surface, and the eye above it; each stage is a step above.
TerrainModel BuildTerrain(const Dem& dem, const Camera& camera, const GridParams& params) {
  Timer timer;
  TerrainModel model;
  const DemInfo& info = dem.info();
  CheckViewpointOnDem(dem, camera);
  std::optional<Box2> cropCrs = ChooseCrop(camera, info, params, model);
  if (!cropCrs) return model;
  WarnAboutRead(ResampleGrid(dem, camera, params, *cropCrs, model), model);
  MarkDataEdges(info.footprintBox, model);
  CheckAndFillVoids(info, camera.originXY(), params, model);
  WarnAboutNodataOutside(info, params, model);
  model.ingestSeconds = timer.Lap();

  model.surface.emplace(
      NetFromGrid(model.grid, camera.originXY(), camera.params().verticalExaggeration));
  model.surfaceSeconds = timer.Lap();
  CheckEyeAboveSurface(dem, camera, model);
  return model;
}

}  // namespace penrelief::terrain
