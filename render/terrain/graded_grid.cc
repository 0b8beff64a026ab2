#include "render/terrain/graded_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/format.h"

namespace penrelief::terrain {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Each round over the node budget raises the node size on screen by this factor.
constexpr double kNodePxGrowth = 1.25;

long long FloorMod(long long n, long long m) {
  return ((n % m) + m) % m;
}

// The least distance from `v` to [lo, hi].
double DistanceTo(double v, double lo, double hi) {
  return v < lo ? lo - v : (v > hi ? v - hi : 0.0);
}

// Steps from node n0 (finest-lattice units) towards `dir` (+1 or -1) until the
// box end is covered or the next step would leave the footprint; appends the
// nodes passed. No finer steps at the footprint's end: the far edge keeps the
// far field's spacing, so the fine levels are read only near the eye.
void Walk(long long n0, int dir, double boxEnd, long long insideEnd, double eye, double acrossM,
          const GradingRule& rule, std::vector<long long>& out) {
  const double h = rule.finestM;
  long long m = 1;
  for (long long n = n0; dir > 0 ? n * h < boxEnd : n * h > boxEnd;) {
    const double d = std::hypot(n * h - eye, acrossM);
    long long s = std::min(1ll << rule.LevelOf(rule.WantedAt(d)), 2 * m);
    while (s > m && FloorMod(n, s) != 0) s /= 2;
    if (dir > 0 ? n + s > insideEnd : n - s < insideEnd) break;
    n += dir * s;
    m = s;
    out.push_back(n);
  }
}

// Bilinear within a uniform level grid at a CRS point, over the corners that
// have data; NaN where the nearest corner is a void (so voids keep their
// extent at the level's resolution, and a node on the lattice takes its own value).
double Bilinear(const ControlGrid& g, glm::dvec2 crs) {
  const glm::dvec2 f = (crs - g.origin) / g.spacing;
  const int i0 = std::clamp(static_cast<int>(std::floor(f.x)), 0, std::max(0, g.nx - 2));
  const int j0 = std::clamp(static_cast<int>(std::floor(f.y)), 0, std::max(0, g.ny - 2));
  const int i1 = std::min(i0 + 1, g.nx - 1), j1 = std::min(j0 + 1, g.ny - 1);
  const double fx = std::clamp(f.x - i0, 0.0, 1.0), fy = std::clamp(f.y - j0, 0.0, 1.0);
  if (std::isnan(g.at(fx < 0.5 ? i0 : i1, fy < 0.5 ? j0 : j1))) return kNaN;
  const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  const double z[4] = {g.at(i0, j0), g.at(i1, j0), g.at(i0, j1), g.at(i1, j1)};
  double sum = 0.0, weight = 0.0;
  for (int k = 0; k < 4; ++k)
    if (w[k] > 0.0 && !std::isnan(z[k])) sum += w[k] * z[k], weight += w[k];
  return sum / weight;
}

// The uniform grid of spacing h over `box` (grown outward to its lattice) inside
// the footprint box, read from the DEM; at least 2 nodes a side where the footprint allows.
ControlGrid ReadLevel(const Dem& dem, const Box2& box, const Box2& footprintBox, double h,
                      ReadReport& report) {
  double x0 = std::max(std::floor(box.min.x / h), std::ceil(footprintBox.min.x / h));
  double x1 = std::min(std::ceil(box.max.x / h), std::floor(footprintBox.max.x / h));
  double y0 = std::max(std::floor(box.min.y / h), std::ceil(footprintBox.min.y / h));
  double y1 = std::min(std::ceil(box.max.y / h), std::floor(footprintBox.max.y / h));
  x1 = std::max(x1, x0 + 1);
  y1 = std::max(y1, y0 + 1);
  return dem.Resample({x0 * h, y0 * h}, static_cast<int>(x1 - x0 + 1),
                      static_cast<int>(y1 - y0 + 1), h, &report);
}

}  // namespace

double GradingRule::WantedAt(double distanceM) const {
  const double w =
      orthoPxPerM > 0 ? nodePx / orthoPxPerM : (focalPx > 0 ? nodePx * distanceM / focalPx : 0.0);
  return std::max(finestM, w);
}

double GradingRule::Wanted(glm::dvec2 crs) const {
  const double dz = std::max(0.0, eyeCrs.z - groundTopM);
  const glm::dvec2 d = crs - glm::dvec2(eyeCrs);
  return WantedAt(std::sqrt(d.x * d.x + d.y * d.y + dz * dz));
}

int GradingRule::LevelOf(double wanted) const {
  return std::clamp(NearestPowerOfTwoExponent(wanted / finestM), 0, std::max(0, levels - 1));
}

double GradingRule::SpacingOf(int level) const {
  return finestM * static_cast<double>(1ll << level);
}

GradingRule GradingFor(const Camera& camera, double finestM, int levels, double nodePx,
                       double groundTopM) {
  GradingRule r;
  r.finestM = finestM;
  r.levels = levels;
  r.nodePx = nodePx;
  const glm::dvec3 eye = camera.eye();
  r.eyeCrs = {eye.x + camera.originXY().x, eye.y + camera.originXY().y, eye.z};
  if (camera.orthographic())
    r.orthoPxPerM = camera.PxPerMetre(1.0);
  else
    r.focalPx = camera.focalPx();
  r.groundTopM = groundTopM;
  return r;
}

std::vector<double> GradeAxis(double boxLo, double boxHi, double insideLo, double insideHi,
                              double eye, double acrossM, const GradingRule& rule) {
  const double h = rule.finestM;
  const long long nLo = static_cast<long long>(std::ceil(insideLo / h));
  const long long nHi = static_cast<long long>(std::floor(insideHi / h));
  const long long aLo = std::max(nLo, static_cast<long long>(std::floor(boxLo / h)));
  const long long aHi = std::min(nHi, static_cast<long long>(std::ceil(boxHi / h)));
  if (aHi < aLo) return {};
  const long long n0 = std::clamp(static_cast<long long>(std::llround(eye / h)), aLo, aHi);
  std::vector<long long> down, up;
  Walk(n0, -1, boxLo, nLo, eye, acrossM, rule, down);
  Walk(n0, +1, boxHi, nHi, eye, acrossM, rule, up);
  std::vector<double> out;
  out.reserve(down.size() + 1 + up.size());
  for (auto it = down.rbegin(); it != down.rend(); ++it) out.push_back(*it * h);
  out.push_back(n0 * h);
  for (long long n : up) out.push_back(n * h);
  return out;
}

GradedSpan ChooseGradedSpan(const Box2& boxCrs, const Box2& footprintBox, GradingRule rule,
                            int maxNodes) {
  GradedSpan span;
  const double dz = std::max(0.0, rule.eyeCrs.z - rule.groundTopM);
  const double acrossX = std::hypot(DistanceTo(rule.eyeCrs.y, boxCrs.min.y, boxCrs.max.y), dz);
  const double acrossY = std::hypot(DistanceTo(rule.eyeCrs.x, boxCrs.min.x, boxCrs.max.x), dz);
  for (bool first = true;; first = false) {
    span.xs = GradeAxis(boxCrs.min.x, boxCrs.max.x, footprintBox.min.x, footprintBox.max.x,
                        rule.eyeCrs.x, acrossX, rule);
    span.ys = GradeAxis(boxCrs.min.y, boxCrs.max.y, footprintBox.min.y, footprintBox.max.y,
                        rule.eyeCrs.y, acrossY, rule);
    const double nx = static_cast<double>(span.xs.size()), ny = static_cast<double>(span.ys.size());
    if (first && !(nx >= 4 && ny >= 4))
      ThrowUsage("the control grid would be " + FormatNumber(nx) + " x " + FormatNumber(ny) +
                 " nodes at grid.spacing_m = " + FormatNumber(rule.finestM) +
                 "; at least 4 x 4 are needed (a smaller spacing or a larger extent)");
    if (nx * ny <= maxNodes) break;
    if (first) span.nodesAsked = nx * ny;
    if (rule.nodePx * kNodePxGrowth <= kMaxNodePx) {
      rule.nodePx *= kNodePxGrowth;
    } else if (nx >= 8 && ny >= 8) {
      rule.finestM *= 2.0;
    } else {
      ThrowUsage("the control grid would be " + FormatNumber(nx) + " x " + FormatNumber(ny) +
                 " nodes at " + FormatNumber(rule.finestM) +
                 " m spacing, more than grid.max_nodes = " + std::to_string(maxNodes) +
                 "; raise grid.max_nodes or set grid.extent");
    }
  }
  span.rule = rule;
  return span;
}

namespace {

// The nodes that use one level: their index range and CRS extent.
struct LevelNodes {
  int i0 = std::numeric_limits<int>::max(), i1 = -1, j0 = std::numeric_limits<int>::max(), j1 = -1;
  Box2 crs;
  void Add(int i, int j, glm::dvec2 p) {
    i0 = std::min(i0, i), i1 = std::max(i1, i), j0 = std::min(j0, j), j1 = std::max(j1, j);
    crs.Extend(p);
  }
  bool Empty() const { return i1 < 0; }
};

// Per node of one axis, the level of the steps around it: the mean of the
// levels (log2 of step over the finest) of the two steps on either side, so
// it ramps over three nodes where the spacing doubles.
std::vector<double> AxisLevels(const std::vector<double>& nodes, double finest) {
  const int n = static_cast<int>(nodes.size());
  std::vector<double> stepLevel(static_cast<size_t>(std::max(1, n - 1)), 0.0);
  for (int k = 0; k + 1 < n; ++k) stepLevel[k] = std::log2((nodes[k + 1] - nodes[k]) / finest);
  std::vector<double> out(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    double sum = 0.0;
    for (int d = -2; d <= 1; ++d) sum += stepLevel[std::clamp(k + d, 0, n - 2)];
    out[k] = std::max(0.0, sum / 4.0);
  }
  return out;
}

// Each node's level and its share of the next one up: the coarser of its
// column's and its row's (AxisLevels), so a node far along one axis takes the
// heights of the coarse spacing there; and the nodes each level serves.
std::vector<LevelNodes> AssignLevels(const ControlGrid& g, const GradingRule& rule,
                                     std::vector<uint8_t>& level, std::vector<float>& up) {
  std::vector<LevelNodes> nodes(static_cast<size_t>(std::max(1, rule.levels)));
  const std::vector<double> lx = AxisLevels(g.xs, rule.finestM),
                            ly = AxisLevels(g.ys, rule.finestM);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const size_t k = static_cast<size_t>(j) * g.nx + i;
      const double lambda = std::min(std::max(lx[i], ly[j]), rule.levels - 1.0);
      const int l = std::min(static_cast<int>(lambda), rule.levels - 1);
      const double t = lambda - l;
      level[k] = static_cast<uint8_t>(l);
      up[k] = static_cast<float>(t);
      nodes[l].Add(i, j, g.NodeXY(i, j));
      if (t > 0) nodes[l + 1].Add(i, j, g.NodeXY(i, j));
    }
  return nodes;
}

// Whether every step of both axes is the finest spacing.
bool AxesUniform(const GradedSpan& span) {
  auto uniform = [&](const std::vector<double>& v) {
    for (size_t k = 1; k < v.size(); ++k)
      if (v[k] - v[k - 1] != span.rule.finestM) return false;
    return true;
  };
  return uniform(span.xs) && uniform(span.ys);
}

// Adds level l's heights to the nodes it serves: a node's own level gives (1 -
// t) of it, the next level up t; where one of the two is void the other
// alone, where both are the node is void.
template <typename ValueAt>
void Blend(ControlGrid& g, const LevelNodes& at, int l, const std::vector<uint8_t>& level,
           const std::vector<float>& up, const ValueAt& valueAt) {
  for (int j = at.j0; j <= at.j1; ++j)
    for (int i = at.i0; i <= at.i1; ++i) {
      const size_t k = static_cast<size_t>(j) * g.nx + i;
      const double t = up[k];
      if (level[k] == l) {
        const double v = valueAt(g.NodeXY(i, j));
        g.z[k] = t > 0 && !std::isnan(v) ? (1.0 - t) * v : v;
      } else if (level[k] + 1 == l && t > 0) {
        const double v = valueAt(g.NodeXY(i, j));
        if (std::isnan(g.z[k]))
          g.z[k] = v;
        else if (std::isnan(v))
          g.z[k] /= 1.0 - t;
        else
          g.z[k] += t * v;
      }
    }
}

}  // namespace

ControlGrid ResampleGraded(const Dem& dem, const GradedSpan& span, const Box2& footprintBox,
                           std::vector<ReadReport>& reads) {
  const GradingRule& rule = span.rule;
  // Axes at the finest spacing throughout: the uniform grid itself.
  if (AxesUniform(span)) {
    reads.emplace_back();
    return dem.Resample({span.xs.front(), span.ys.front()}, static_cast<int>(span.xs.size()),
                        static_cast<int>(span.ys.size()), rule.finestM, &reads.back());
  }
  ControlGrid g;
  g.nx = static_cast<int>(span.xs.size());
  g.ny = static_cast<int>(span.ys.size());
  g.spacing = rule.finestM;
  g.origin = {span.xs.front(), span.ys.front()};
  g.xs = span.xs;
  g.ys = span.ys;
  const size_t n = static_cast<size_t>(g.nx) * g.ny;
  std::vector<uint8_t> level(n);
  std::vector<float> up(n);
  const std::vector<LevelNodes> nodes = AssignLevels(g, rule, level, up);
  g.z.assign(n, kNaN);
  for (int l = 0; l < rule.levels; ++l) {
    if (nodes[l].Empty()) continue;
    // The finest level's nodes are on its lattice; a coarser one's are
    // bracketed by a node more all round.
    const double h = rule.SpacingOf(l);
    const double grow = l == 0 ? 0.0 : h;
    const Box2 grown{nodes[l].crs.min - grow, nodes[l].crs.max + grow};
    reads.emplace_back();
    const ControlGrid lg = ReadLevel(dem, grown, footprintBox, h, reads.back());
    Blend(g, nodes[l], l, level, up, [&](glm::dvec2 p) { return Bilinear(lg, p); });
  }
  return g;
}

}  // namespace penrelief::terrain
