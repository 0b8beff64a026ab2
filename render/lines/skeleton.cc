#include "render/lines/skeleton.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>

#include "core/timer.h"

namespace penrelief::lines {
namespace {

constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};

// Upstream area that gives the widest line, in thresholds.
constexpr double kFullWidthAreas = 100.0;

// The flow grid's samples: parameters, world points, and whether the surface exists there.
FlowGrid SampleFlowGrid(const terrain::BSplineSurface& s, int samplesPerSpan,
                        const SurfaceExists& exists) {
  FlowGrid f;
  const int k = std::max(1, samplesPerSpan);
  f.nx = s.patchesU() * k + 1;
  f.ny = s.patchesV() * k + 1;
  for (int i = 0; i < f.nx; ++i) f.us.push_back(static_cast<double>(i) / k);
  for (int j = 0; j < f.ny; ++j) f.vs.push_back(static_cast<double>(j) / k);
  const size_t n = static_cast<size_t>(f.nx) * f.ny;
  std::vector<terrain::SurfacePoint> pts(n);
  s.EvaluateGrid(f.us, f.vs, pts);
  f.world.resize(n);
  f.inside.assign(n, 1);
  for (size_t q = 0; q < n; ++q) {
    f.world[q] = pts[q].p;
    if (exists && !exists(pts[q].p)) f.inside[q] = 0;
  }
  return f;
}

// The depression-filled surface: each sample's filled height, the sample it was flooded
// from, and the flood's pop order (filled height never decreases along it).
struct Flood {
  std::vector<double> filled;
  std::vector<uint32_t> floodFrom;
  std::vector<uint32_t> order;
};

// Priority-Flood: from the outlets (the grid's edge and samples beside the
// outside) inwards in order of filled height; a sample reached from a lower
// one is raised to it, so every depression drains over its spill point.
Flood PriorityFlood(const FlowGrid& f, int sign) {
  const size_t n = f.world.size();
  auto height = [&](size_t q) { return sign * f.world[q].z; };
  Flood fl{std::vector<double>(n, 0.0), std::vector<uint32_t>(n, FlowGrid::kNoReceiver), {}};
  std::vector<uint8_t> seen(n, 0);
  fl.order.reserve(n);
  using Item = std::pair<double, uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  auto isOutlet = [&](int i, int j) {
    if (i == 0 || j == 0 || i == f.nx - 1 || j == f.ny - 1) return true;
    for (int d = 0; d < 8; ++d)
      if (!f.inside[static_cast<size_t>(j + kDy[d]) * f.nx + (i + kDx[d])]) return true;
    return false;
  };
  for (int j = 0; j < f.ny; ++j)
    for (int i = 0; i < f.nx; ++i) {
      size_t q = static_cast<size_t>(j) * f.nx + i;
      if (!f.inside[q] || !isOutlet(i, j)) continue;
      fl.filled[q] = height(q);
      seen[q] = 1;
      open.push({fl.filled[q], static_cast<uint32_t>(q)});
    }
  while (!open.empty()) {
    auto [h, q] = open.top();
    open.pop();
    fl.order.push_back(q);
    int i = static_cast<int>(q % static_cast<uint32_t>(f.nx)),
        j = static_cast<int>(q / static_cast<uint32_t>(f.nx));
    for (int d = 0; d < 8; ++d) {
      int a = i + kDx[d], b = j + kDy[d];
      if (a < 0 || b < 0 || a >= f.nx || b >= f.ny) continue;
      size_t r = static_cast<size_t>(b) * f.nx + a;
      if (seen[r] || !f.inside[r]) continue;
      seen[r] = 1;
      fl.filled[r] = std::max(height(r), h);
      fl.floodFrom[r] = q;
      open.push({fl.filled[r], static_cast<uint32_t>(r)});
    }
  }
  return fl;
}

// D8 on the filled surface: the steepest lower neighbour; on a filled flat
// the sample it was flooded from (earlier in the order, no higher), so
// every path ends at an outlet and none loops. Water leaves the surface
// at an outlet (it does not run along the grid's edge).
void AssignReceivers(const Flood& fl, FlowGrid& f) {
  f.receiver.assign(f.world.size(), FlowGrid::kNoReceiver);
  for (uint32_t q : fl.order) {
    if (fl.floodFrom[q] == FlowGrid::kNoReceiver) continue;
    int i = static_cast<int>(q % static_cast<uint32_t>(f.nx)),
        j = static_cast<int>(q / static_cast<uint32_t>(f.nx));
    double best = 0.0;
    uint32_t to = fl.floodFrom[q];
    for (int d = 0; d < 8; ++d) {
      int a = i + kDx[d], b = j + kDy[d];
      if (a < 0 || b < 0 || a >= f.nx || b >= f.ny) continue;
      size_t r = static_cast<size_t>(b) * f.nx + a;
      if (!f.inside[r] || !(fl.filled[r] < fl.filled[q])) continue;
      double drop =
          (fl.filled[q] - fl.filled[r]) / glm::length(glm::dvec2(f.world[r] - f.world[q]));
      if (drop > best) {
        best = drop;
        to = static_cast<uint32_t>(r);
      }
    }
    f.receiver[q] = to;
  }
}

// Upstream area: each sample's ground cell, passed down in reverse flood order.
void AccumulateArea(const std::vector<uint32_t>& order, FlowGrid& f) {
  f.areaM2.assign(f.world.size(), 0.0);
  for (uint32_t q : order) {
    int i = static_cast<int>(q % static_cast<uint32_t>(f.nx)),
        j = static_cast<int>(q / static_cast<uint32_t>(f.nx));
    auto at = [&](int a, int b) {
      return glm::dvec2(f.world[static_cast<size_t>(std::clamp(b, 0, f.ny - 1)) * f.nx +
                                static_cast<size_t>(std::clamp(a, 0, f.nx - 1))]);
    };
    double w = 0.5 * (at(i + 1, j).x - at(i - 1, j).x);
    double h = 0.5 * (at(i, j + 1).y - at(i, j - 1).y);
    f.areaM2[q] = w * h;
  }
  for (auto it = order.rbegin(); it != order.rend(); ++it)
    if (f.receiver[*it] != FlowGrid::kNoReceiver) f.areaM2[f.receiver[*it]] += f.areaM2[*it];
}

}  // namespace

// Drainage on the sampled surface: fill depressions, route D8, accumulate area.
FlowGrid RouteFlow(const terrain::BSplineSurface& s, int samplesPerSpan, int sign,
                   const SurfaceExists& exists) {
  FlowGrid f = SampleFlowGrid(s, samplesPerSpan, exists);
  const Flood flood = PriorityFlood(f, sign);
  AssignReceivers(flood, f);
  AccumulateArea(flood.order, f);
  return f;
}

namespace {

// A line's width at a sample of drained area `area`, `fromHead` samples below its head.
using WidthAt = std::function<float(double area, int fromHead)>;

// The lines of one flow grid where the drained area is at least `t`: from
// each head down to an outlet or to the larger stream it joins (the largest
// donor continues through a junction).
size_t TraceLines(const terrain::BSplineSurface& s, const FlowGrid& f, double t,
                  const WidthAt& widthFor, StrokeClass cls, StrokeSet& out, size_t minSamples = 2) {
  const size_t n = f.receiver.size();
  std::vector<uint32_t> mainDonor(n, FlowGrid::kNoReceiver);
  std::vector<uint8_t> hasDonor(n, 0);
  for (size_t q = 0; q < n; ++q) {
    uint32_t r = f.receiver[q];
    if (!(f.areaM2[q] >= t) || r == FlowGrid::kNoReceiver) continue;
    hasDonor[r] = 1;
    uint32_t& m = mainDonor[r];
    if (m == FlowGrid::kNoReceiver || f.areaM2[q] > f.areaM2[m] ||
        (f.areaM2[q] == f.areaM2[m] && q < m))
      m = static_cast<uint32_t>(q);
  }
  size_t lines = 0;
  std::vector<uint32_t> path;
  std::vector<glm::dvec2> uv, smooth;
  std::vector<glm::dvec3> pts;
  std::vector<float> ws;
  for (size_t head = 0; head < n; ++head) {
    if (!(f.areaM2[head] >= t) || hasDonor[head]) continue;
    path.assign(1, static_cast<uint32_t>(head));
    for (uint32_t q = static_cast<uint32_t>(head);;) {
      uint32_t r = f.receiver[q];
      if (r == FlowGrid::kNoReceiver) break;
      path.push_back(r);
      if (mainDonor[r] != q) break;  // joins a larger stream, which goes on
      q = r;
    }
    if (path.size() < minSamples) continue;
    // D8 paths turn in steps of 45 degrees: smooth them in parameter space
    // (two passes of a 1-2-1 filter, ends fixed) and lift them onto the
    // surface, with a point between samples so chords follow it.
    uv.clear();
    for (uint32_t q : path)
      uv.push_back({f.us[q % static_cast<uint32_t>(f.nx)], f.vs[q / static_cast<uint32_t>(f.nx)]});
    for (int pass = 0; pass < 2; ++pass) {
      smooth = uv;
      for (size_t i = 1; i + 1 < uv.size(); ++i)
        smooth[i] = 0.25 * uv[i - 1] + 0.5 * uv[i] + 0.25 * uv[i + 1];
      uv.swap(smooth);
    }
    pts.clear();
    ws.clear();
    for (size_t i = 0; i < uv.size(); ++i) {
      const size_t at = std::min(i, path.size() - 2);
      float w = widthFor(f.areaM2[path[at]], static_cast<int>(at));
      pts.push_back(s.Position(uv[i].x, uv[i].y));
      ws.push_back(w);
      if (i + 1 < uv.size()) {
        glm::dvec2 m = 0.5 * (uv[i] + uv[i + 1]);
        pts.push_back(s.Position(m.x, m.y));
        ws.push_back(w);
      }
    }
    ws.back() = ws[ws.size() - 2];
    out.Add(cls, pts, ws);
    ++lines;
  }
  return lines;
}

}  // namespace

void ExtractSkeleton(const terrain::BSplineSurface& s, const SkeletonParams& params,
                     const SurfaceExists& exists, StrokeSet& out, SkeletonStats* statsOut) {
  Timer timer;
  SkeletonStats stats;
  const double t = params.minAreaM2;
  // Graded by accumulation: minWidthPt at the threshold, maxWidthPt at 100 times it.
  const WidthAt widthFor = [&](double area, int) {
    double g = std::clamp(std::log(area / t) / std::log(kFullWidthAreas), 0.0, 1.0);
    return static_cast<float>(params.minWidthPt + (params.maxWidthPt - params.minWidthPt) * g);
  };
  if (params.valleys) {
    FlowGrid valleys = RouteFlow(s, params.samplesPerSpan, 1, exists);
    stats.samples = valleys.receiver.size();
    stats.valleyLines = TraceLines(s, valleys, t, widthFor, StrokeClass::Skeleton, out);
  }
  if (params.ridges) {
    FlowGrid ridges = RouteFlow(s, params.samplesPerSpan, -1, exists);
    stats.samples = ridges.receiver.size();
    stats.ridgeLines = TraceLines(s, ridges, t, widthFor, StrokeClass::Skeleton, out);
  }
  stats.seconds = timer.Lap();
  if (statsOut) *statsOut = stats;
}

double RiverWidthPt(const RiverParams& p, double areaM2, int fromSource) {
  const double grown = p.minWidthPt * std::pow(std::max(1.0, areaM2 / p.minAreaM2), p.exponent);
  const double w = std::min(std::max(p.minWidthPt, p.maxWidthPt), grown);
  if (p.taperSamples <= 0 || fromSource >= p.taperSamples) return w;
  const double f = static_cast<double>(std::max(0, fromSource)) / p.taperSamples;
  return w * (0.25 + 0.75 * f);
}

void ExtractRivers(const terrain::BSplineSurface& s, const SkeletonParams& grid,
                   const RiverParams& rivers, const SurfaceExists& exists, StrokeSet& out,
                   SkeletonStats* statsOut) {
  Timer timer;
  SkeletonStats stats = statsOut ? *statsOut : SkeletonStats{};
  FlowGrid valleys = RouteFlow(s, grid.samplesPerSpan, 1, exists);
  stats.samples = valleys.receiver.size();
  const WidthAt widthFor = [&](double area, int fromHead) {
    return static_cast<float>(RiverWidthPt(rivers, area, fromHead));
  };
  // A tributary shorter than its taper is a stub, not a river: left out.
  stats.riverLines = TraceLines(s, valleys, rivers.minAreaM2, widthFor, StrokeClass::Water, out,
                                static_cast<size_t>(std::max(2, rivers.taperSamples + 1)));
  stats.seconds += timer.Lap();
  if (statsOut) *statsOut = stats;
}

}  // namespace penrelief::lines
