// Chaining a drawing's lines end to end (the linemerge step of plotter
// pipelines such as vpype).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <set>

#include "toolpath/toolpath.h"

namespace penrelief::toolpath {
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

// Walks chains of lines end to end: each free line end clustered with the
// others within the tolerance, and a chain continued by the unused end (same
// layer) that carries on its heading most straightly.
class Chainer {
 public:
  Chainer(const Drawing& d, double tol, ChainWork& work)
      : d_(d),
        n_(d.lines.size()),
        tol_(tol),
        work_(work),
        ends_(Ends(d)),
        node_(ClusterEndpoints(ends_, tol, work.endComparisons)),
        atStart_(2 * n_ + 1, 0),
        atEnds_(2 * n_),
        used_(n_, 0),
        dirOf_(2 * n_),
        layerOf_(2 * n_) {
    // Incidence: for each cluster, the line ends that touch it (compressed rows).
    for (uint32_t e = 0; e < 2 * n_; ++e) ++atStart_[node_[e] + 1];
    for (size_t i = 1; i < atStart_.size(); ++i) atStart_[i] += atStart_[i - 1];
    std::vector<uint32_t> fill(atStart_.begin(), atStart_.end() - 1);
    for (uint32_t e = 0; e < 2 * n_; ++e) atEnds_[fill[node_[e]]++] = e;
    for (uint32_t e = 0; e < 2 * n_; ++e) {
      dirOf_[e] = Direction(e / 2, e % 2 == 0);
      layerOf_[e] = d.lines[e / 2].layer;
    }
    index_.emplace(ends_, node_, atStart_, atEnds_, layerOf_, dirOf_, tol, work);
  }

  // Ends at clusters where an odd number of ends meet first, so chains run end
  // to end; then the rest (closed loops).
  std::vector<uint32_t> Starts() const {
    std::vector<uint32_t> starts;
    starts.reserve(2 * n_);
    for (uint32_t e = 0; e < 2 * n_; ++e)
      if (Degree(node_[e]) % 2 == 1) starts.push_back(e);
    for (uint32_t e = 0; e < 2 * n_; ++e)
      if (Degree(node_[e]) % 2 == 0) starts.push_back(e);
    return starts;
  }

  bool Used(uint32_t end) const { return used_[end / 2] != 0; }

  // The chain from `startEnd` into pts and widths.
  void Walk(uint32_t startEnd, std::vector<glm::dvec2>& pts, std::vector<float>& widths) {
    pts.clear();
    widths.clear();
    uint32_t e = startEnd;
    const uint16_t layer = d_.lines[startEnd / 2].layer;
    while (e != UINT32_MAX) {
      const uint32_t line = e / 2;
      const bool reversed = e % 2 == 1;  // entered at its end
      used_[line] = 1;
      index_->Remove(2 * line);
      index_->Remove(2 * line + 1);
      AppendLine(d_, d_.lines[line], reversed, pts, widths);
      const uint32_t exitEnd = reversed ? 2 * line : 2 * line + 1;
      glm::dvec2 heading = -Direction(line, exitEnd % 2 == 0);
      e = Next(exitEnd, heading, layer);
    }
  }

 private:
  static std::vector<glm::dvec2> Ends(const Drawing& d) {
    std::vector<glm::dvec2> ends(2 * d.lines.size());
    for (size_t i = 0; i < d.lines.size(); ++i) {
      ends[2 * i] = d.pts[d.lines[i].first];
      ends[2 * i + 1] = d.pts[d.lines[i].first + d.lines[i].count - 1];
    }
    return ends;
  }
  uint32_t Degree(uint32_t cluster) const { return atStart_[cluster + 1] - atStart_[cluster]; }
  glm::dvec2 Direction(uint32_t line, bool fromStart) const {
    const Drawing::Line& l = d_.lines[line];
    glm::dvec2 a = fromStart ? d_.pts[l.first] : d_.pts[l.first + l.count - 1];
    glm::dvec2 b = fromStart ? d_.pts[l.first + 1] : d_.pts[l.first + l.count - 2];
    glm::dvec2 v = b - a;
    double len = glm::length(v);
    return len > 0 ? v / len : v;
  }
  // The unused line end at `exitEnd`'s cluster (same layer) that continues
  // `heading` most straightly; UINT32_MAX when none.
  uint32_t Next(uint32_t exitEnd, glm::dvec2 heading, uint16_t layer) {
    if (index_->Indexed(exitEnd)) return index_->Next(exitEnd, heading);
    uint32_t best = UINT32_MAX;
    double bestDot = -2;
    const uint32_t cluster = node_[exitEnd];
    for (uint32_t k = atStart_[cluster]; k < atStart_[cluster + 1]; ++k) {
      const uint32_t e = atEnds_[k];
      const uint32_t line = e / 2;
      ++work_.candidates;
      if (used_[line] || d_.lines[line].layer != layer) continue;
      // Clusters are transitive; a join itself never spans more than the tolerance.
      ++work_.endComparisons;
      if (glm::distance(ends_[e], ends_[exitEnd]) > tol_) continue;
      double dot = glm::dot(heading, dirOf_[e]);
      if (dot > bestDot) bestDot = dot, best = e;
    }
    return best;
  }

  const Drawing& d_;
  const size_t n_;
  const double tol_;
  ChainWork& work_;
  const std::vector<glm::dvec2> ends_;
  const std::vector<uint32_t> node_;
  std::vector<uint32_t> atStart_, atEnds_;
  std::vector<uint8_t> used_;
  std::vector<glm::dvec2> dirOf_;
  std::vector<uint16_t> layerOf_;
  std::optional<EndIndex> index_;
};

}  // namespace

Drawing ChainLines(const Drawing& d, double tol, double minLength, int64_t* droppedLines,
                   ChainWork* workOut) {
  int64_t dropped = 0;
  ChainWork work;
  Chainer chainer(d, tol, work);
  Drawing out;
  out.pageWidthMm = d.pageWidthMm;
  out.pageHeightMm = d.pageHeightMm;
  out.layers = d.layers;
  std::vector<glm::dvec2> pts;
  std::vector<float> widths;
  for (uint32_t startEnd : chainer.Starts()) {
    if (chainer.Used(startEnd)) continue;
    chainer.Walk(startEnd, pts, widths);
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
    l.layer = d.lines[startEnd / 2].layer;
    out.lines.push_back(l);
    out.pts.insert(out.pts.end(), pts.begin(), pts.end());
    out.widthMm.insert(out.widthMm.end(), widths.begin(), widths.end());
  }
  if (droppedLines) *droppedLines = dropped;
  if (workOut) *workOut = work;
  return out;
}

}  // namespace penrelief::toolpath
