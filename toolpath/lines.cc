// Placement, chaining and simplification of a drawing's lines (the linemerge
// and linesimplify steps of plotter pipelines such as vpype).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <set>

#include "core/error.h"
#include "core/format.h"
#include "core/segment.h"
#include "toolpath/toolpath.h"

namespace penrelief::toolpath {

ToolpathParams ResolveParams(ToolpathParams p, double penWidthMm) {
  if (p.minLengthMm < 0) p.minLengthMm = penWidthMm / 4;
  if (p.simplifyToleranceMm < 0) p.simplifyToleranceMm = penWidthMm / 4;
  return p;
}

Placement PlaceOnArea(const Drawing& drawing, const machine::MachineProfile& m) {
  Placement pl;
  pl.rotationDeg = m.rotationDeg;
  const bool turned = m.rotationDeg == 90 || m.rotationDeg == 270;
  const double w = turned ? drawing.pageHeightMm : drawing.pageWidthMm;
  const double h = turned ? drawing.pageWidthMm : drawing.pageHeightMm;
  const double availW = m.areaWidthMm - 2 * m.marginMm, availH = m.areaHeightMm - 2 * m.marginMm;
  if (!(w > 0 && h > 0))
    ThrowData("the drawing has an empty page (" + FormatNumber(w) + " x " + FormatNumber(h) +
              " mm)");
  if (m.fit == machine::PageFit::Fit) {
    pl.scale = std::min(availW / w, availH / h);
  } else if (w > availW + 1e-9 || h > availH + 1e-9) {
    ThrowData("the drawing's page (" + FormatNumber(w) + " x " + FormatNumber(h) +
              " mm) does not fit the drawable area inside the margins (" + FormatNumber(availW) +
              " x " + FormatNumber(availH) + " mm) of " + m.path + "; set page.fit = \"fit\"");
  }
  pl.offsetMm = {m.marginMm, m.marginMm};
  if (m.center) pl.offsetMm += glm::dvec2(availW - w * pl.scale, availH - h * pl.scale) * 0.5;
  return pl;
}

Drawing ApplyPlacement(const Drawing& d, const Placement& pl, const machine::MachineProfile&) {
  Drawing out = d;
  const double W = d.pageWidthMm, H = d.pageHeightMm;
  for (glm::dvec2& p : out.pts) {
    glm::dvec2 r = p;
    switch (pl.rotationDeg) {
      case 90:
        r = {H - p.y, p.x};
        break;
      case 180:
        r = {W - p.x, H - p.y};
        break;
      case 270:
        r = {p.y, W - p.x};
        break;
      default:
        break;
    }
    p = r * pl.scale + pl.offsetMm;
  }
  for (float& w : out.widthMm) w = static_cast<float>(w * pl.scale);
  const bool turned = pl.rotationDeg == 90 || pl.rotationDeg == 270;
  out.pageWidthMm = (turned ? H : W) * pl.scale;
  out.pageHeightMm = (turned ? W : H) * pl.scale;
  return out;
}

void CheckPlacedDrawing(const Drawing& d, const machine::MachineProfile& m) {
  constexpr double kSlack = 4e-4;
  for (size_t li = 0; li < d.lines.size(); ++li) {
    const Drawing::Line& l = d.lines[li];
    for (uint32_t k = l.first; k < l.first + l.count; ++k) {
      const glm::dvec2 p = d.pts[k];
      if (!std::isfinite(p.x) || !std::isfinite(p.y))
        ThrowData("line " + std::to_string(li + 1) + " of the drawing has a point (vertex " +
                  std::to_string(k - l.first + 1) +
                  ") that is not a finite number once placed on the area: the input's "
                  "coordinates or transforms overflow (NaN or infinity)");
      if (p.x < -kSlack || p.y < -kSlack || p.x > m.areaWidthMm + kSlack ||
          p.y > m.areaHeightMm + kSlack)
        ThrowData("line " + std::to_string(li + 1) + " of the drawing reaches (" +
                  FormatNumber(p.x) + ", " + FormatNumber(p.y) +
                  ") mm on the area, outside the drawable area of " + m.path + " (0..." +
                  FormatNumber(m.areaWidthMm) + " x 0..." + FormatNumber(m.areaHeightMm) +
                  " mm): the drawing has geometry beyond its page");
      const double w = d.widthMm[k];
      if (!std::isfinite(w) || w < 0 || w > kMaxWidthMm)
        ThrowData("line " + std::to_string(li + 1) + " of the drawing is " + FormatNumber(w) +
                  " mm wide on the area; widths must be finite and at most " +
                  FormatNumber(kMaxWidthMm) + " mm");
    }
  }
}

namespace {

// Endpoint clusters: endpoints within `tol` (transitively) share an id. Cells
// are tol / sqrt(2) wide, so the ends in one cell are all within tol of each
// other and join at once; two nearby cells join when any pair of their distinct
// points is within tol. Coincident ends cost one comparison, not one each.
std::vector<uint32_t> ClusterEndpoints(const std::vector<glm::dvec2>& ends, double tol,
                                       int64_t& comparisons) {
  std::vector<uint32_t> parent(ends.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  const double cell = std::max(tol, 1e-6) / std::sqrt(2.0) * (1 - 1e-12);
  auto cellOf = [&](glm::dvec2 p) {
    return std::pair<int64_t, int64_t>(static_cast<int64_t>(std::floor(p.x / cell)),
                                       static_cast<int64_t>(std::floor(p.y / cell)));
  };
  auto key = [](int64_t cx, int64_t cy) {
    return (static_cast<uint64_t>(cx + (1LL << 31)) << 32) |
           static_cast<uint64_t>(cy + (1LL << 31));
  };
  // Ends sorted by cell, then position: each cell is a run, its distinct points a sub-list.
  std::vector<uint32_t> order(ends.size());
  std::vector<uint64_t> keyOf(ends.size());
  for (uint32_t i = 0; i < ends.size(); ++i) {
    auto [cx, cy] = cellOf(ends[i]);
    keyOf[i] = key(cx, cy);
    order[i] = i;
  }
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    if (keyOf[a] != keyOf[b]) return keyOf[a] < keyOf[b];
    if (ends[a].x != ends[b].x) return ends[a].x < ends[b].x;
    if (ends[a].y != ends[b].y) return ends[a].y < ends[b].y;
    return a < b;
  });
  struct Cell {
    uint64_t key;
    uint32_t first;                  // one end of the cell (all are joined to it)
    std::vector<uint32_t> distinct;  // one end per distinct position
  };
  std::vector<Cell> cells;
  for (size_t k = 0; k < order.size(); ++k) {
    const uint32_t e = order[k];
    if (cells.empty() || cells.back().key != keyOf[e]) {
      cells.push_back({keyOf[e], e, {e}});
      continue;
    }
    Cell& c = cells.back();
    parent[find(e)] = find(c.first);
    if (ends[c.distinct.back()] != ends[e]) c.distinct.push_back(e);
  }
  auto cellIndex = [&](uint64_t k) -> size_t {
    auto it = std::lower_bound(cells.begin(), cells.end(), k,
                               [](const Cell& c, uint64_t v) { return c.key < v; });
    return it != cells.end() && it->key == k ? static_cast<size_t>(it - cells.begin())
                                             : cells.size();
  };
  for (size_t ci = 0; ci < cells.size(); ++ci) {
    const Cell& a = cells[ci];
    auto [cx, cy] = cellOf(ends[a.first]);
    for (int64_t dx = -2; dx <= 2; ++dx)
      for (int64_t dy = -2; dy <= 2; ++dy) {
        const size_t cj = cellIndex(key(cx + dx, cy + dy));
        if (cj >= cells.size() || cj <= ci) continue;  // each pair of cells once
        const Cell& b = cells[cj];
        if (find(a.first) == find(b.first)) continue;
        bool joined = false;
        for (uint32_t p : a.distinct) {
          for (uint32_t q : b.distinct)
            if (++comparisons, glm::distance(ends[p], ends[q]) <= tol) {
              parent[find(p)] = find(q);
              joined = true;
              break;
            }
          if (joined) break;
        }
      }
  }
  std::vector<uint32_t> id(ends.size());
  for (uint32_t i = 0; i < ends.size(); ++i) id[i] = find(i);
  return id;
}

// The free line ends at the large clusters, for picking the straightest
// continuation in logarithmic time: per distinct position and layer, the ends
// by the angle of their direction (and those without one), and the distinct
// positions within the tolerance of each.
class EndIndex {
 public:
  static constexpr uint32_t kSmallCluster = 64;  // smaller clusters are scanned

  EndIndex(const std::vector<glm::dvec2>& ends, const std::vector<uint32_t>& node,
           const std::vector<uint32_t>& atStart, const std::vector<uint32_t>& atEnds,
           const std::vector<uint16_t>& layerOf, const std::vector<glm::dvec2>& dir, double tol,
           ChainWork& work)
      : dir_(dir), slotOf_(ends.size(), UINT32_MAX), work_(work) {
    std::vector<uint32_t> members;
    for (uint32_t e = 0; e < ends.size(); ++e) {
      const uint32_t c = node[e];
      if (atStart[c + 1] - atStart[c] <= kSmallCluster || atEnds[atStart[c]] != e) continue;
      // Cluster c, seen at its first end: its distinct (position, layer) slots.
      members.assign(atEnds.begin() + atStart[c], atEnds.begin() + atStart[c + 1]);
      std::sort(members.begin(), members.end(), [&](uint32_t a, uint32_t b) {
        if (ends[a].x != ends[b].x) return ends[a].x < ends[b].x;
        if (ends[a].y != ends[b].y) return ends[a].y < ends[b].y;
        return layerOf[a] != layerOf[b] ? layerOf[a] < layerOf[b] : a < b;
      });
      const size_t firstSlot = slots_.size();
      for (uint32_t m : members) {
        if (slots_.size() == firstSlot || ends[slots_.back().at] != ends[m] ||
            slots_.back().layer != layerOf[m])
          slots_.push_back({m, layerOf[m], {}, {}, {}, {}});
        Slot& s = slots_.back();
        slotOf_[m] = static_cast<uint32_t>(slots_.size() - 1);
        s.byEnd.insert(m);
        if (dir[m] == glm::dvec2(0))
          s.undirected.insert(m);
        else
          s.byAngle.insert({std::atan2(dir[m].y, dir[m].x), m});
      }
      for (size_t i = firstSlot; i < slots_.size(); ++i)
        for (size_t j = firstSlot; j < slots_.size(); ++j)
          if (slots_[i].layer == slots_[j].layer &&
              (++work_.endComparisons,
               glm::distance(ends[slots_[i].at], ends[slots_[j].at]) <= tol))
            slots_[i].near.push_back(static_cast<uint32_t>(j));
    }
  }

  bool Indexed(uint32_t e) const { return slotOf_[e] != UINT32_MAX; }

  void Remove(uint32_t e) {
    if (!Indexed(e)) return;
    Slot& s = slots_[slotOf_[e]];
    s.byEnd.erase(e);
    if (dir_[e] == glm::dvec2(0))
      s.undirected.erase(e);
    else
      s.byAngle.erase({std::atan2(dir_[e].y, dir_[e].x), e});
  }

  // As the linear scan: the free end (same layer, within tol of `exitEnd`)
  // whose direction has the largest dot with `heading`, the lowest end on ties.
  uint32_t Next(uint32_t exitEnd, glm::dvec2 heading) const {
    uint32_t best = UINT32_MAX;
    double bestDot = -2;
    auto consider = [&](uint32_t e, double dot) {
      ++work_.candidates;
      if (dot > bestDot || (dot == bestDot && e < best)) bestDot = dot, best = e;
    };
    const bool undirectedHeading = heading == glm::dvec2(0);
    const double h = std::atan2(heading.y, heading.x);
    for (uint32_t si : slots_[slotOf_[exitEnd]].near) {
      const Slot& s = slots_[si];
      if (s.byEnd.empty()) continue;
      if (undirectedHeading) {
        consider(*s.byEnd.begin(), 0.0);
        continue;
      }
      if (!s.undirected.empty()) consider(*s.undirected.begin(), 0.0);
      if (s.byAngle.empty()) continue;
      // The nearest angles on either side, each the lowest end at its angle.
      auto after = s.byAngle.lower_bound({h, 0});
      if (after == s.byAngle.end()) after = s.byAngle.begin();
      auto before = after == s.byAngle.begin() ? std::prev(s.byAngle.end()) : std::prev(after);
      before = s.byAngle.lower_bound({before->first, 0});
      for (auto it : {after, before}) consider(it->second, glm::dot(heading, dir_[it->second]));
    }
    return best;
  }

 private:
  struct Slot {
    uint32_t at;  // an end at the slot's position
    uint16_t layer;
    std::set<uint32_t> byEnd;
    std::set<uint32_t> undirected;
    std::set<std::pair<double, uint32_t>> byAngle;
    std::vector<uint32_t> near;  // slots within tol, this one included
  };
  const std::vector<glm::dvec2>& dir_;
  std::vector<uint32_t> slotOf_;
  std::vector<Slot> slots_;
  ChainWork& work_;
};

// Appends line `l` of `src` to the polyline being built, forwards or reversed;
// widths stay with their segments.
void AppendLine(const Drawing& src, const Drawing::Line& l, bool reversed,
                std::vector<glm::dvec2>& pts, std::vector<float>& widths) {
  const uint32_t n = l.count;
  for (uint32_t j = 0; j < n; ++j) {
    const uint32_t k = reversed ? l.first + n - 1 - j : l.first + j;
    // Reversed, the segment starting at vertex j is the original segment n-2-j.
    const uint32_t wk = reversed ? l.first + (j + 1 < n ? n - 2 - j : 0) : k;
    if (!pts.empty()) {
      // A repeated point adds no segment; a bridge between lines takes the next segment's width.
      if (glm::distance(pts.back(), src.pts[k]) <= 1e-9) {
        if (j + 1 < n) widths.back() = src.widthMm[wk];
        continue;
      }
      if (j == 0) widths.back() = src.widthMm[wk];
    }
    pts.push_back(src.pts[k]);
    widths.push_back(src.widthMm[wk]);
  }
  if (!widths.empty() && widths.size() >= 2) widths.back() = widths[widths.size() - 2];
}

}  // namespace

Drawing ChainLines(const Drawing& d, double tol, double minLength, int64_t* droppedLines,
                   ChainWork* workOut) {
  int64_t dropped = 0;
  ChainWork work;
  const size_t n = d.lines.size();
  std::vector<glm::dvec2> ends(2 * n);
  for (size_t i = 0; i < n; ++i) {
    ends[2 * i] = d.pts[d.lines[i].first];
    ends[2 * i + 1] = d.pts[d.lines[i].first + d.lines[i].count - 1];
  }
  const std::vector<uint32_t> node = ClusterEndpoints(ends, tol, work.endComparisons);
  // Incidence: for each cluster, the line ends that touch it (compressed rows).
  std::vector<uint32_t> atStart(2 * n + 1, 0), atEnds(2 * n);
  for (uint32_t e = 0; e < 2 * n; ++e) ++atStart[node[e] + 1];
  for (size_t i = 1; i < atStart.size(); ++i) atStart[i] += atStart[i - 1];
  {
    std::vector<uint32_t> fill(atStart.begin(), atStart.end() - 1);
    for (uint32_t e = 0; e < 2 * n; ++e) atEnds[fill[node[e]]++] = e;
  }
  auto degree = [&](uint32_t cluster) { return atStart[cluster + 1] - atStart[cluster]; };

  std::vector<uint8_t> used(n, 0);
  auto direction = [&](uint32_t line, bool fromStart) {
    const Drawing::Line& l = d.lines[line];
    glm::dvec2 a = fromStart ? d.pts[l.first] : d.pts[l.first + l.count - 1];
    glm::dvec2 b = fromStart ? d.pts[l.first + 1] : d.pts[l.first + l.count - 2];
    glm::dvec2 v = b - a;
    double len = glm::length(v);
    return len > 0 ? v / len : v;
  };
  std::vector<glm::dvec2> dirOf(2 * n);
  std::vector<uint16_t> layerOf(2 * n);
  for (uint32_t e = 0; e < 2 * n; ++e) {
    dirOf[e] = direction(e / 2, e % 2 == 0);
    layerOf[e] = d.lines[e / 2].layer;
  }
  EndIndex index(ends, node, atStart, atEnds, layerOf, dirOf, tol, work);
  // The unused line end at `cluster` (same layer) that continues `heading` most
  // straightly; UINT32_MAX when none.
  auto next = [&](uint32_t exitEnd, glm::dvec2 heading, uint16_t layer) {
    if (index.Indexed(exitEnd)) return index.Next(exitEnd, heading);
    uint32_t best = UINT32_MAX;
    double bestDot = -2;
    const uint32_t cluster = node[exitEnd];
    for (uint32_t k = atStart[cluster]; k < atStart[cluster + 1]; ++k) {
      const uint32_t e = atEnds[k];
      const uint32_t line = e / 2;
      ++work.candidates;
      if (used[line] || d.lines[line].layer != layer) continue;
      // Clusters are transitive; a join itself never spans more than the tolerance.
      ++work.endComparisons;
      if (glm::distance(ends[e], ends[exitEnd]) > tol) continue;
      double dot = glm::dot(heading, dirOf[e]);
      if (dot > bestDot) bestDot = dot, best = e;
    }
    return best;
  };

  Drawing out;
  out.pageWidthMm = d.pageWidthMm;
  out.pageHeightMm = d.pageHeightMm;
  out.layers = d.layers;
  // Start chains at clusters where an odd number of ends meet, so chains run
  // end to end; then whatever is left (closed loops).
  std::vector<uint32_t> starts;
  starts.reserve(2 * n);
  for (uint32_t e = 0; e < 2 * n; ++e)
    if (degree(node[e]) % 2 == 1) starts.push_back(e);
  for (uint32_t e = 0; e < 2 * n; ++e)
    if (degree(node[e]) % 2 == 0) starts.push_back(e);

  std::vector<glm::dvec2> pts;
  std::vector<float> widths;
  for (uint32_t startEnd : starts) {
    const uint32_t first = startEnd / 2;
    if (used[first]) continue;
    pts.clear();
    widths.clear();
    uint32_t e = startEnd;
    const uint16_t layer = d.lines[first].layer;
    while (e != UINT32_MAX) {
      const uint32_t line = e / 2;
      const bool reversed = e % 2 == 1;  // entered at its end
      used[line] = 1;
      index.Remove(2 * line);
      index.Remove(2 * line + 1);
      AppendLine(d, d.lines[line], reversed, pts, widths);
      const uint32_t exitEnd = reversed ? 2 * line : 2 * line + 1;
      glm::dvec2 heading = -direction(line, exitEnd % 2 == 0);
      e = next(exitEnd, heading, layer);
    }
    if (pts.size() < 2) continue;
    double len = 0;
    for (size_t i = 0; i + 1 < pts.size(); ++i) len += glm::distance(pts[i], pts[i + 1]);
    if (len < minLength) {
      ++dropped;
      continue;
    }
    Drawing::Line l;
    l.first = static_cast<uint32_t>(out.pts.size());
    l.count = static_cast<uint32_t>(pts.size());
    l.layer = layer;
    out.lines.push_back(l);
    out.pts.insert(out.pts.end(), pts.begin(), pts.end());
    out.widthMm.insert(out.widthMm.end(), widths.begin(), widths.end());
  }
  if (droppedLines) *droppedLines = dropped;
  if (workOut) *workOut = work;
  return out;
}

namespace {

double PointSegmentDistance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 ab = b - a;
  return std::sqrt(SegmentDistance2(p.x, p.y, a.x, a.y, ab.x, ab.y, glm::dot(ab, ab)));
}

// Marks the vertices Douglas-Peucker keeps in [lo, hi] (both ends kept).
void DouglasPeucker(const glm::dvec2* p, uint32_t lo, uint32_t hi, double tol,
                    std::vector<uint8_t>& keep, std::vector<std::pair<uint32_t, uint32_t>>& stack,
                    std::vector<uint32_t>& ties) {
  stack.clear();
  stack.emplace_back(lo, hi);
  while (!stack.empty()) {
    auto [a, b] = stack.back();
    stack.pop_back();
    double worst = -1;
    uint32_t at = 0;
    // Exact ties (a drawing repeated over itself) split at their middle one,
    // so repeats cost n log n, not n^2; otherwise the first farthest point.
    ties.clear();
    for (uint32_t i = a + 1; i < b; ++i) {
      double dist = PointSegmentDistance(p[i], p[a], p[b]);
      if (dist > worst) {
        worst = dist, at = i;
        ties.clear();
      }
      if (dist == worst) ties.push_back(i);
    }
    if (ties.size() > 2) at = ties[ties.size() / 2];
    if (worst > tol) {
      keep[at] = 1;
      stack.emplace_back(a, at);
      stack.emplace_back(at, b);
    }
  }
}

}  // namespace

Drawing SimplifyLines(const Drawing& d, double tol, double* maxDeviationMm) {
  Drawing out;
  out.pageWidthMm = d.pageWidthMm;
  out.pageHeightMm = d.pageHeightMm;
  out.layers = d.layers;
  out.lines.reserve(d.lines.size());
  std::vector<uint8_t> keep;
  std::vector<std::pair<uint32_t, uint32_t>> stack;
  std::vector<uint32_t> ties;
  double worstKept = 0;
  for (const Drawing::Line& l : d.lines) {
    const glm::dvec2* p = d.pts.data() + l.first;
    const float* w = d.widthMm.data() + l.first;
    keep.assign(l.count, 0);
    keep[0] = keep[l.count - 1] = 1;
    // Runs of one width are simplified alone; their ends are where widths change.
    uint32_t runStart = 0;
    for (uint32_t i = 1; i < l.count; ++i) {
      const bool last = i == l.count - 1;
      if (last || w[i] != w[i - 1]) {
        keep[i] = 1;
        DouglasPeucker(p, runStart, i, tol, keep, stack, ties);
        runStart = i;
      }
    }
    Drawing::Line nl = l;
    nl.first = static_cast<uint32_t>(out.pts.size());
    uint32_t prevKept = 0;
    for (uint32_t i = 0; i < l.count; ++i) {
      if (!keep[i]) continue;
      for (uint32_t j = prevKept + 1; j < i; ++j)
        worstKept = std::max(worstKept, PointSegmentDistance(p[j], p[prevKept], p[i]));
      out.pts.push_back(p[i]);
      out.widthMm.push_back(w[i]);
      prevKept = i;
    }
    nl.count = static_cast<uint32_t>(out.pts.size()) - nl.first;
    out.lines.push_back(nl);
  }
  if (maxDeviationMm) *maxDeviationMm = worstKept;
  return out;
}

}  // namespace penrelief::toolpath
