// The order pen paths are drawn in: greedy nearest neighbour with reversal,
// then 2-opt and Or-opt on the pen-up moves (Lin and Kernighan's neighbour
// lists and don't-look bits, as in Bentley, "Fast algorithms for geometric
// travelling salesman problems", 1992).
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "toolpath/toolpath.h"

namespace penrelief::toolpath {

double TravelModel::TravelSeconds(double d) const {
  if (d <= 0) return 0;
  const double v = travelMmS, a = accelMmS2;
  if (d <= v * v / a) return 2.0 * std::sqrt(d / a);
  return d / v + v / a;
}

TravelModel TravelModel::From(const machine::MachineProfile& m) {
  TravelModel t;
  t.travelMmS = m.travelFeedMmMin / 60.0;
  t.drawMmS = m.drawFeedMmMin / 60.0;
  t.accelMmS2 = m.accelMmS2;
  t.liftSeconds = (m.penUpDwellMs + m.penDownDwellMs) / 1000.0 + t.drawMmS / t.accelMmS2;
  if (m.penKind == machine::PenKind::Servo)
    t.liftSeconds += 2 * m.penMoveMs / 1000.0;  // firmware waits
  if (m.penKind == machine::PenKind::ZAxis) {
    const double dz = m.zUpMm - m.zDownMm, v = m.zFeedMmMin / 60.0, a = m.zAccelMmS2;
    t.liftSeconds += 2 * (dz <= v * v / a ? 2.0 * std::sqrt(dz / a) : dz / v + v / a);
  }
  return t;
}

namespace {

// Paths [first, first + count) from `start` to `end`.
PlanTotals RunTotals(const PenPlan& plan, size_t first, size_t count, glm::dvec2 start,
                     glm::dvec2 end) {
  PlanTotals t;
  glm::dvec2 at = start;
  for (size_t i = first; i < first + count; ++i) {
    const PenPath& p = plan.paths[i];
    if (p.pts.empty()) continue;
    t.penUpMm += glm::distance(at, p.pts.front());
    for (size_t k = 0; k + 1 < p.pts.size(); ++k)
      t.penDownMm += glm::distance(p.pts[k], p.pts[k + 1]);
    t.points += static_cast<int64_t>(p.pts.size());
    ++t.penLifts;
    at = p.pts.back();
  }
  t.penUpMm += glm::distance(at, end);
  return t;
}

}  // namespace

PlanTotals PartTotals(const PenPlan& plan, size_t part) {
  if (plan.parts.empty()) return RunTotals(plan, 0, plan.paths.size(), plan.homeMm, plan.homeMm);
  const PlanPart& p = plan.parts[part];
  return RunTotals(plan, p.first, p.count, part == 0 ? plan.homeMm : plan.parkMm,
                   part + 1 == plan.parts.size() ? plan.homeMm : plan.parkMm);
}

PlanTotals Totals(const PenPlan& plan) {
  if (plan.parts.size() <= 1)
    return RunTotals(plan, 0, plan.paths.size(), plan.homeMm, plan.homeMm);
  PlanTotals t;
  for (size_t k = 0; k < plan.parts.size(); ++k) {
    const PlanTotals p = PartTotals(plan, k);
    t.penDownMm += p.penDownMm;
    t.penUpMm += p.penUpMm;
    t.penLifts += p.penLifts;
    t.points += p.points;
  }
  return t;
}

namespace {

// A uniform grid over points for radius and nearest queries.
class PointGrid {
 public:
  PointGrid(const std::vector<glm::dvec2>& pts, double cell) : pts_(pts), cell_(cell) {
    lo_ = glm::dvec2(std::numeric_limits<double>::max());
    glm::dvec2 hi(-std::numeric_limits<double>::max());
    for (const glm::dvec2& p : pts) lo_ = glm::min(lo_, p), hi = glm::max(hi, p);
    if (pts.empty()) lo_ = hi = glm::dvec2(0.0);
    nx_ = std::max(1, static_cast<int>((hi.x - lo_.x) / cell_) + 1);
    ny_ = std::max(1, static_cast<int>((hi.y - lo_.y) / cell_) + 1);
    start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
    for (const glm::dvec2& p : pts) ++start_[Cell(p) + 1];
    for (size_t i = 1; i < start_.size(); ++i) start_[i] += start_[i - 1];
    items_.resize(pts.size());
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (uint32_t i = 0; i < pts.size(); ++i) items_[fill[Cell(pts[i])]++] = i;
  }
  // Calls f(index) for points in cells within `rings` of p's cell.
  template <class F>
  void Visit(glm::dvec2 p, int rings, F&& f) const {
    const int cx = CellX(p.x), cy = CellY(p.y);
    for (int y = std::max(0, cy - rings); y <= std::min(ny_ - 1, cy + rings); ++y)
      for (int x = std::max(0, cx - rings); x <= std::min(nx_ - 1, cx + rings); ++x) {
        const size_t c = static_cast<size_t>(y) * nx_ + x;
        for (uint32_t k = start_[c]; k < start_[c + 1]; ++k) f(items_[k]);
      }
  }
  // Calls f(index) for points in the ring of cells exactly `ring` away.
  template <class F>
  void VisitRing(glm::dvec2 p, int ring, F&& f) const {
    const int cx = CellX(p.x), cy = CellY(p.y);
    for (int y = cy - ring; y <= cy + ring; ++y) {
      if (y < 0 || y >= ny_) continue;
      const bool edgeRow = y == cy - ring || y == cy + ring;
      for (int x = cx - ring; x <= cx + ring; x += edgeRow ? 1 : 2 * ring) {
        if (x >= 0 && x < nx_) {
          const size_t c = static_cast<size_t>(y) * nx_ + x;
          for (uint32_t k = start_[c]; k < start_[c + 1]; ++k) f(items_[k]);
        }
        if (ring == 0) break;
      }
    }
  }
  // The `k` nearest points to p that `keep` accepts, as (distance, index),
  // nearest first (ties by index): rings of cells until the next ring cannot
  // hold a nearer one than the k-th found.
  template <class Keep>
  void Nearest(glm::dvec2 p, size_t k, Keep&& keep,
               std::vector<std::pair<double, uint32_t>>& out) const {
    out.clear();
    for (int ring = 0; ring <= MaxRing(); ++ring) {
      if (out.size() >= k) {
        std::nth_element(out.begin(), out.begin() + static_cast<long>(k - 1), out.end());
        if (out[k - 1].first <= RingReach(ring)) break;
      }
      VisitRing(p, ring, [&](uint32_t i) {
        if (keep(i)) out.emplace_back(glm::distance(p, pts_[i]), i);
      });
    }
    std::sort(out.begin(), out.end());
    if (out.size() > k) out.resize(k);
  }
  int MaxRing() const { return std::max(nx_, ny_); }
  double cell() const { return cell_; }
  // Distance from p to the nearest point a ring of cells away can hold.
  double RingReach(int ring) const { return ring <= 0 ? 0.0 : (ring - 1) * cell_; }

 private:
  int CellX(double x) const {
    return std::clamp(static_cast<int>((x - lo_.x) / cell_), 0, nx_ - 1);
  }
  int CellY(double y) const {
    return std::clamp(static_cast<int>((y - lo_.y) / cell_), 0, ny_ - 1);
  }
  size_t Cell(glm::dvec2 p) const { return static_cast<size_t>(CellY(p.y)) * nx_ + CellX(p.x); }
  const std::vector<glm::dvec2>& pts_;
  double cell_;
  glm::dvec2 lo_;
  int nx_ = 1, ny_ = 1;
  std::vector<uint32_t> start_, items_;
};

double CellFor(const std::vector<glm::dvec2>& pts) {
  glm::dvec2 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (const glm::dvec2& p : pts) lo = glm::min(lo, p), hi = glm::max(hi, p);
  if (pts.empty()) return 1.0;
  const double area = std::max((hi.x - lo.x) * (hi.y - lo.y), 1e-6);
  const double n = static_cast<double>(pts.size());
  // Ends in a line (a pen's few strokes, each of an odd number of passes)
  // have no area: no more cells along the longer side than there are ends,
  // or a far query walks rings of empty cells.
  const double side = std::max(hi.x - lo.x, hi.y - lo.y);
  return std::max({1e-3, 2.0 * std::sqrt(area / n), side / n});
}

// Node 2i is path i's first point, 2i+1 its last.
std::vector<glm::dvec2> EndpointNodes(const std::vector<PenPath>& paths) {
  std::vector<glm::dvec2> nodes(2 * paths.size());
  for (size_t i = 0; i < paths.size(); ++i)
    nodes[2 * i] = paths[i].pts.front(), nodes[2 * i + 1] = paths[i].pts.back();
  return nodes;
}

}  // namespace

PenPlan OrderGreedy(std::vector<PenPath> paths, glm::dvec2 home, const TravelModel& model,
                    const InkCoverage* coverage, double maxJoinMm) {
  PenPlan plan;
  plan.homeMm = home;
  const size_t n = paths.size();
  const std::vector<glm::dvec2> ends = EndpointNodes(paths);
  const PointGrid grid(ends, CellFor(ends));
  std::vector<uint8_t> used(n, 0);
  glm::dvec2 at = home;
  constexpr int kJoinCandidates = 10;
  std::vector<std::pair<double, uint32_t>> near;
  bool penDown = false;  // whether a path has been drawn that a join could extend
  for (size_t step = 0; step < n; ++step) {
    // The nearest free ends (several when a join may be possible).
    const size_t want = coverage && penDown ? kJoinCandidates : 1;
    grid.Nearest(
        at, want, [&](uint32_t e) { return !used[e / 2]; }, near);
    uint32_t pick = near.front().second;
    bool join = false;
    if (coverage && penDown) {
      double best = model.liftSeconds + model.TravelSeconds(near.front().first);
      for (const auto& [d, e] : near) {
        if (d > maxJoinMm) break;
        const double cost = d / model.drawMmS;
        if (cost < best && coverage->Covers(at, ends[e])) {
          pick = e, join = true;
          break;
        }
      }
    }
    const uint32_t pi = pick / 2;
    used[pi] = 1;
    PenPath& p = paths[pi];
    if (pick % 2 == 1) std::reverse(p.pts.begin(), p.pts.end());
    if (join) {
      PenPath& prev = plan.paths.back();
      prev.pts.insert(prev.pts.end(), p.pts.begin(), p.pts.end());
      prev.passes = static_cast<uint16_t>(std::min(65535, prev.passes + p.passes));
    } else {
      plan.paths.push_back(std::move(p));
    }
    at = plan.paths.back().pts.back();
    penDown = true;
  }
  return plan;
}

namespace {

// The tour home -> paths -> home as an array of (path, reversed), with the
// position of each path; node 2p is path p's first point, 2p+1 its last.
class Tour {
 public:
  Tour(const PenPlan& plan) : plan_(plan), n_(plan.paths.size()) {
    order_.resize(n_);
    rev_.assign(n_, 0);
    pos_.resize(n_);
    for (uint32_t i = 0; i < n_; ++i) order_[i] = i, pos_[i] = i;
  }
  size_t size() const { return n_; }
  // Start and end point of the element at position k; -1 and n are home.
  glm::dvec2 S(int64_t k) const {
    if (k < 0 || k >= static_cast<int64_t>(n_)) return plan_.homeMm;
    const PenPath& p = plan_.paths[order_[k]];
    return rev_[order_[k]] ? p.pts.back() : p.pts.front();
  }
  glm::dvec2 E(int64_t k) const {
    if (k < 0 || k >= static_cast<int64_t>(n_)) return plan_.homeMm;
    const PenPath& p = plan_.paths[order_[k]];
    return rev_[order_[k]] ? p.pts.front() : p.pts.back();
  }
  int64_t Pos(uint32_t path) const { return pos_[path]; }
  // Whether node (2p + e) is currently the end (E) of its path.
  bool IsEnd(uint32_t node) const { return ((node & 1) != 0) != (rev_[node / 2] != 0); }
  void Reverse(int64_t i, int64_t j) {  // positions i..j inclusive
    while (i < j) {
      std::swap(order_[i], order_[j]);
      pos_[order_[i]] = static_cast<uint32_t>(i);
      pos_[order_[j]] = static_cast<uint32_t>(j);
      rev_[order_[i]] ^= 1;
      rev_[order_[j]] ^= 1;
      ++i, --j;
    }
    if (i == j) rev_[order_[i]] ^= 1;
  }
  // Moves the element at position i to sit just after position j (j != i, i-1), flipped or not.
  void Move(int64_t i, int64_t j, bool flip) {
    const uint32_t p = order_[i];
    if (j > i) {
      for (int64_t k = i; k < j; ++k)
        order_[k] = order_[k + 1], pos_[order_[k]] = static_cast<uint32_t>(k);
      order_[j] = p, pos_[p] = static_cast<uint32_t>(j);
    } else {
      for (int64_t k = i; k > j + 1; --k)
        order_[k] = order_[k - 1], pos_[order_[k]] = static_cast<uint32_t>(k);
      order_[j + 1] = p, pos_[p] = static_cast<uint32_t>(j + 1);
    }
    if (flip) rev_[p] ^= 1;
  }
  void Apply(PenPlan& plan) const {
    std::vector<PenPath> out(n_);
    for (size_t k = 0; k < n_; ++k) {
      out[k] = std::move(plan.paths[order_[k]]);
      if (rev_[order_[k]]) std::reverse(out[k].pts.begin(), out[k].pts.end());
    }
    plan.paths = std::move(out);
  }

 private:
  const PenPlan& plan_;
  size_t n_;
  std::vector<uint32_t> order_, pos_;
  std::vector<uint8_t> rev_;
};

}  // namespace

namespace {

constexpr int kNeighbours = 8;  // nearest other-path endpoints kept per node

// The kNeighbours nearest other-path endpoints of every node, nearest first, padded with
// UINT32_MAX. (Out of line, with TryOrOpt inline, the search's loop compiles as tightly as
// one function: callgrind counts the same work.)
[[gnu::noinline]] std::vector<uint32_t> NearestEndpoints(const std::vector<glm::dvec2>& nodes) {
  std::vector<uint32_t> nbr(nodes.size() * kNeighbours, UINT32_MAX);
  const PointGrid grid(nodes, CellFor(nodes));
  std::vector<std::pair<double, uint32_t>> found;
  for (uint32_t a = 0; a < nodes.size(); ++a) {
    grid.Nearest(
        nodes[a], kNeighbours, [&](uint32_t b) { return b / 2 != a / 2; }, found);
    for (size_t k = 0; k < found.size(); ++k) nbr[a * kNeighbours + k] = found[k].second;
  }
  return nbr;
}

// Paths 0..n-1 in a seeded shuffle, so runs are repeatable.
std::deque<uint32_t> SeededOrder(size_t n, uint64_t seed) {
  std::vector<uint32_t> ids(n);
  for (uint32_t i = 0; i < n; ++i) ids[i] = i;
  uint64_t s = seed * 6364136223846793005ULL + 1442695040888963407ULL;
  for (size_t i = n - 1; i > 0; --i) {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    std::swap(ids[i], ids[(s >> 33) % (i + 1)]);
  }
  return std::deque<uint32_t>(ids.begin(), ids.end());
}

// 2-opt and Or-opt on a tour's pen-up moves, over a work queue of paths whose
// surroundings changed (don't-look bits).
class LocalSearch {
 public:
  LocalSearch(const PenPlan& plan, const TravelModel& model, uint64_t seed)
      : plan_(plan),
        model_(model),
        nodes_(EndpointNodes(plan.paths)),
        nbr_(NearestEndpoints(nodes_)),
        tour_(plan),
        queue_(SeededOrder(plan.paths.size(), seed)),
        queued_(plan.paths.size(), 1) {}

  // Looks at queued paths until none is left (true) or `maxLooks` looks are spent.
  bool Run(int64_t maxLooks) {
    int64_t looks = 0;
    while (!queue_.empty() && looks++ < maxLooks) {
      const uint32_t p = queue_.front();
      queue_.pop_front();
      queued_[p] = 0;
      if (Look(p)) {
        // Neighbours of the changed edges get another look.
        for (int e = 0; e < 2; ++e)
          for (int k = 0; k < kNeighbours; ++k) {
            const uint32_t q = nbr_[(2 * p + e) * kNeighbours + k];
            if (q != UINT32_MAX) Push(q / 2);
          }
      }
    }
    return queue_.empty();
  }
  const Tour& tour() const { return tour_; }

 private:
  double T(glm::dvec2 a, glm::dvec2 b) const { return model_.TravelSeconds(glm::distance(a, b)); }
  void Push(uint32_t path) {
    if (!queued_[path]) queued_[path] = 1, queue_.push_back(path);
  }

  // Tries both ends of path p against their neighbours; makes the first improving move
  // and queues p and the neighbour's path.
  bool Look(uint32_t p) {
    for (int e = 0; e < 2; ++e) {
      const uint32_t x = 2 * p + static_cast<uint32_t>(e);
      const bool xEnd = tour_.IsEnd(x);
      const int64_t px = tour_.Pos(p);
      for (int k = 0; k < kNeighbours; ++k) {
        const uint32_t q = nbr_[x * kNeighbours + k];
        if (q == UINT32_MAX) break;
        const bool qEnd = tour_.IsEnd(q);
        const int64_t pq = tour_.Pos(q / 2);
        if (xEnd == qEnd ? TryTwoOpt(xEnd, px, pq) : TryOrOpt(p, e, qEnd, px, pq)) {
          Push(p);
          Push(q / 2);
          return true;
        }
      }
    }
    return false;
  }

  // 2-opt: the travel edges leaving both ends (E side) or entering both starts
  // (S side) are swapped for X-Q and their partners' edge, when that is faster.
  bool TryTwoOpt(bool xEnd, int64_t px, int64_t pq) {
    int64_t a, b;  // travel edges (E[a], S[a+1]) and (E[b], S[b+1]), a < b
    if (xEnd)
      a = std::min(px, pq), b = std::max(px, pq);
    else
      a = std::min(px, pq) - 1, b = std::max(px, pq) - 1;
    if (a == b) return false;
    const double delta = T(tour_.E(a), tour_.S(a + 1)) + T(tour_.E(b), tour_.S(b + 1)) -
                         T(tour_.E(a), tour_.E(b)) - T(tour_.S(a + 1), tour_.S(b + 1));
    if (delta <= 1e-9) return false;
    tour_.Reverse(a + 1, b);
    return true;
  }

  // Or-opt: moves path p (at position px) next to Q's path (at pq), its end e facing Q,
  // when that is faster.
  [[gnu::always_inline]] bool TryOrOpt(uint32_t p, int e, bool qEnd, int64_t px, int64_t pq) {
    const int64_t i = px;
    const double removeGain = T(tour_.E(i - 1), tour_.S(i)) + T(tour_.E(i), tour_.S(i + 1)) -
                              T(tour_.E(i - 1), tour_.S(i + 1));
    // Q is an end: insert after pq with X as p's new start; Q a start: before pq with X as
    // p's end.
    const int64_t j = qEnd ? pq : pq - 1;  // insert between j and j+1
    if (j == i || j == i - 1) return false;
    const glm::dvec2 other = e == 0 ? plan_.paths[p].pts.back() : plan_.paths[p].pts.front();
    const glm::dvec2 xp = nodes_[2 * p + static_cast<uint32_t>(e)];
    const glm::dvec2 in = qEnd ? xp : other, out = qEnd ? other : xp;
    const double addCost =
        T(tour_.E(j), in) + T(out, tour_.S(j + 1)) - T(tour_.E(j), tour_.S(j + 1));
    if (removeGain - addCost <= 1e-9) return false;
    // After the move p's start must be `in`.
    const bool startIsFirst = in == plan_.paths[p].pts.front();
    tour_.Move(i, j, startIsFirst != tour_.IsEnd(2 * p + 1));
    return true;
  }

  const PenPlan& plan_;
  const TravelModel& model_;
  const std::vector<glm::dvec2> nodes_;
  const std::vector<uint32_t> nbr_;  // kNeighbours per node
  Tour tour_;
  std::deque<uint32_t> queue_;
  std::vector<uint8_t> queued_;
};

}  // namespace

// Local search from the given order: neighbour lists, a seeded work queue, then 2-opt
// and Or-opt moves until no path improves or the work bound is spent.
bool ImproveOrder(PenPlan& plan, const TravelModel& model, int passes, uint64_t seed) {
  const size_t n = plan.paths.size();
  if (n < 3) return true;
  // The work bound: looks at a path (its two ends against their neighbours), not seconds.
  const int64_t maxLooks = static_cast<int64_t>(std::max(passes, 0)) * static_cast<int64_t>(n);
  LocalSearch search(plan, model, seed);
  const bool converged = search.Run(maxLooks);
  search.tour().Apply(plan);
  return converged;
}

}  // namespace penrelief::toolpath
