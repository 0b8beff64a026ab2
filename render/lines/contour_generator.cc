#include "render/lines/contour_generator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "core/timer.h"

namespace penrelief::lines {
namespace {

constexpr uint32_t kNone = UINT32_MAX;

// The cosine of ContourCosine from an evaluated point.
double CosineAt(const terrain::SurfacePoint& sp, const terrain::Camera& camera) {
  glm::dvec3 n = glm::cross(sp.du, sp.dv);
  glm::dvec3 e = camera.ToEye(sp.p);
  double d = glm::length(n) * glm::length(e);
  return d > 0.0 ? glm::dot(n, e) / d : 1.0;
}

// Cells per side each patch needs, 0 for a patch the camera cannot see (its
// control hull outside a frustum plane).
std::vector<int> PatchNeeds(const terrain::BSplineSurface& s, const terrain::Camera& camera,
                            double cellPx, int maxCells) {
  const int pu = s.patchesU(), pv = s.patchesV();
  std::vector<int> need(static_cast<size_t>(pu) * pv, 0);
  const std::array<terrain::Plane, 5> planes = camera.FrustumPlanes();
  for (int j = 0; j < pv; ++j)
    for (int i = 0; i < pu; ++i) {
      std::array<glm::dvec3, 16> hull = s.PatchHull(i, j);
      bool seen = true;
      for (const terrain::Plane& pl : planes) {
        bool allOut = true;
        for (const glm::dvec3& p : hull) allOut = allOut && pl.Distance(p) < 0.0;
        if (allOut) {
          seen = false;
          break;
        }
      }
      if (!seen) continue;
      terrain::Box2 box;
      bool near = false;
      for (const glm::dvec3& p : hull) {
        terrain::ScreenPoint sp = camera.Project(p);
        if (!(sp.depth > camera.nearM())) near = true;
        box.Extend(sp.px);
      }
      double extent = near ? HUGE_VAL : glm::length(box.Size());
      need[static_cast<size_t>(j) * pu + i] =
          std::clamp(static_cast<int>(std::ceil(extent / cellPx)), 1, maxCells);
    }
  return need;
}

class Marcher {
 public:
  Marcher(const terrain::BSplineSurface& s, const terrain::Camera& camera)
      : s_(s), camera_(camera) {}

  // The zero of g on the segment a..b (g(a) = ga, g(b) = gb of opposite
  // signs), by the Illinois variant of false position on the exact surface.
  glm::dvec2 Refine(glm::dvec2 a, glm::dvec2 b, double ga, double gb) const {
    double lo = 0.0, hi = 1.0, flo = ga, fhi = gb;
    int side = 0;
    double t = 0.5;
    for (int it = 0; it < 60; ++it) {
      t = flo != fhi ? (lo * fhi - hi * flo) / (fhi - flo) : 0.5 * (lo + hi);
      if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
      glm::dvec2 uv = glm::mix(a, b, t);
      double f = CosineAt(s_.Evaluate(uv.x, uv.y), camera_);
      if (std::abs(f) < 1e-12 || hi - lo < 1e-12) break;
      if ((f > 0.0) == (fhi > 0.0)) {
        hi = t;
        fhi = f;
        if (side == 1) flo *= 0.5;
        side = 1;
      } else {
        lo = t;
        flo = f;
        if (side == -1) fhi *= 0.5;
        side = -1;
      }
    }
    return glm::mix(a, b, t);
  }

 private:
  const terrain::BSplineSurface& s_;
  const terrain::Camera& camera_;
};

// Each patch gets its own square grid of k x k cells, k a power of two, so
// every grid point lies on one lattice of step 1 / lattice; where a neighbour
// is finer, a cell's side takes the neighbour's points, and cells become
// polygons whose shared sides match exactly (no cracks).
struct CellPlan {
  int lattice = 1;
  std::vector<int> need;  // k per patch, 0 where the camera cannot see it
};

CellPlan PlanCells(const terrain::BSplineSurface& s, const terrain::Camera& camera,
                   const ContourParams& params) {
  CellPlan plan;
  plan.lattice =
      1 << std::clamp(static_cast<int>(std::ceil(std::log2(std::max(1, params.maxCellsPerPatch)))),
                      0, 10);
  double cellPx = params.cellPx;
  for (int attempt = 0; attempt < 8; ++attempt) {
    plan.need = PatchNeeds(s, camera, cellPx, plan.lattice);
    double total = 0;
    for (int& k : plan.need) {
      if (k > 0) k = 1 << static_cast<int>(std::ceil(std::log2(k)));
      total += static_cast<double>(k + 1) * (k + 1);
    }
    if (total <= static_cast<double>(params.maxGridPoints)) break;
    cellPx *= std::sqrt(total / static_cast<double>(params.maxGridPoints)) * 1.05;
  }
  return plan;
}

// Marching squares over every patch's cells: the zero crossings of g on the
// cells' sides, refined once each and linked into chains across cells.
class CrossingGraph {
 public:
  CrossingGraph(const terrain::BSplineSurface& s, const terrain::Camera& camera,
                const CellPlan& plan, ContourStats& stats)
      : s_(s),
        camera_(camera),
        marcher_(s, camera),
        lattice_(plan.lattice),
        need_(plan.need),
        pu_(s.patchesU()),
        pv_(s.patchesV()),
        rowLattice_(static_cast<uint64_t>(pu_) * lattice_ + 1),
        stats_(stats) {}

  void March() {
    for (int pj = 0; pj < pv_; ++pj)
      for (int pi = 0; pi < pu_; ++pi) MarchPatch(pi, pj);
    stats_.crossings = crossUv_.size();
  }

  // Chains of crossings as silhouette strokes where the surface is drawn:
  // from each end first, then the closed loops.
  void Chain(const StyleParams& style, const SurfaceExists& exists, StrokeSet& out);

 private:
  // A polygon vertex: lattice position and g there.
  struct Vertex {
    int64_t lu, lv;
    double g;
  };

  int KOf(int i, int j) const {
    return i < 0 || j < 0 || i >= pu_ || j >= pv_ ? 0 : need_[static_cast<size_t>(j) * pu_ + i];
  }
  uint64_t LatticeId(int64_t lu, int64_t lv) const {
    return static_cast<uint64_t>(lv) * rowLattice_ + static_cast<uint64_t>(lu);
  }
  glm::dvec2 UvOf(const Vertex& v) const {
    return glm::dvec2(static_cast<double>(v.lu) / lattice_, static_cast<double>(v.lv) / lattice_);
  }
  double GAt(int64_t lu, int64_t lv) {
    ++stats_.gridPoints;
    return ContourCosine(s_, camera_,
                         {static_cast<double>(lu) / lattice_, static_cast<double>(lv) / lattice_});
  }
  void Connect(uint32_t x, uint32_t y) {
    (link_[x][0] == kNone ? link_[x][0] : link_[x][1]) = y;
    (link_[y][0] == kNone ? link_[y][0] : link_[y][1]) = x;
  }
  // The crossing on the polygon side a..b, refined once and shared by the
  // two cells beside it (keyed by its lower end and direction).
  uint32_t Crossing(const Vertex& a, const Vertex& b) {
    const bool horizontal = a.lv == b.lv;
    const Vertex& lo = (horizontal ? a.lu < b.lu : a.lv < b.lv) ? a : b;
    uint64_t id = LatticeId(lo.lu, lo.lv) * 2 + (horizontal ? 0 : 1);
    auto [it, fresh] = crossingOf_.try_emplace(id, static_cast<uint32_t>(crossUv_.size()));
    if (fresh) {
      crossUv_.push_back(marcher_.Refine(UvOf(a), UvOf(b), a.g, b.g));
      link_.push_back({kNone, kNone});
    }
    return it->second;
  }

  void MarchPatch(int pi, int pj);
  void Side(int a0, int b0, int a1, int b1, int sub);
  void MarchCell(int pi, int pj, int a, int b);

  const terrain::BSplineSurface& s_;
  const terrain::Camera& camera_;
  Marcher marcher_;
  const int lattice_;
  const std::vector<int>& need_;
  const int pu_, pv_;
  const uint64_t rowLattice_;
  ContourStats& stats_;
  std::unordered_map<uint64_t, uint32_t> crossingOf_;
  std::vector<glm::dvec2> crossUv_;
  std::vector<std::array<uint32_t, 2>> link_;
  // The patch being marched: its cells, g at its grid points, its sides' steps.
  int k_ = 0, step_ = 0, stepS_ = 0, stepE_ = 0, stepN_ = 0, stepW_ = 0;
  int64_t lu0_ = 0, lv0_ = 0;
  std::vector<double> gridU_, gridV_, g_;
  std::vector<terrain::SurfacePoint> pts_;
  std::vector<Vertex> poly_;
  std::vector<uint32_t> cuts_;
};

void CrossingGraph::MarchPatch(int pi, int pj) {
  const int k = KOf(pi, pj);
  if (k == 0) return;
  const int step = lattice_ / k;
  gridU_.resize(static_cast<size_t>(k) + 1);
  gridV_.resize(static_cast<size_t>(k) + 1);
  for (int q = 0; q <= k; ++q) {
    gridU_[static_cast<size_t>(q)] = pi + static_cast<double>(q) / k;
    gridV_[static_cast<size_t>(q)] = pj + static_cast<double>(q) / k;
  }
  pts_.resize(gridU_.size() * gridV_.size());
  s_.EvaluateGrid(gridU_, gridV_, pts_);
  stats_.gridPoints += pts_.size();
  g_.resize(pts_.size());
  bool anyPos = false, anyNeg = false;
  for (size_t q = 0; q < pts_.size(); ++q) {
    g_[q] = CosineAt(pts_[q], camera_);
    (g_[q] > 0.0 ? anyPos : anyNeg) = true;
  }
  // Finer neighbours' points on this patch's sides, lattice step of each side.
  auto sideStep = [&](int ni, int nj) {
    return std::min(step, KOf(ni, nj) ? lattice_ / KOf(ni, nj) : step);
  };
  k_ = k, step_ = step;
  stepS_ = sideStep(pi, pj - 1), stepE_ = sideStep(pi + 1, pj);
  stepN_ = sideStep(pi, pj + 1), stepW_ = sideStep(pi - 1, pj);
  // A patch of one sign whose sides have no finer points cannot hold a
  // crossing the marching would see.
  if (!(anyPos && anyNeg) && stepS_ == step && stepE_ == step && stepN_ == step && stepW_ == step)
    return;
  lu0_ = static_cast<int64_t>(pi) * lattice_, lv0_ = static_cast<int64_t>(pj) * lattice_;
  for (int b = 0; b < k; ++b)
    for (int a = 0; a < k; ++a) MarchCell(pi, pj, a, b);
}

// Appends the side from corner (a0, b0) to (a1, b1) without its end, through
// the lattice points `sub` apart.
void CrossingGraph::Side(int a0, int b0, int a1, int b1, int sub) {
  const Vertex from{
      lu0_ + a0 * step_, lv0_ + b0 * step_,
      g_[static_cast<size_t>(b0) * (static_cast<size_t>(k_) + 1) + static_cast<size_t>(a0)]};
  poly_.push_back(from);
  if (sub >= step_) return;
  const int n = step_ / sub;
  const int64_t du = (a1 - a0) * sub, dv = (b1 - b0) * sub;
  for (int m = 1; m < n; ++m) {
    int64_t lu = from.lu + m * du, lv = from.lv + m * dv;
    poly_.push_back({lu, lv, GAt(lu, lv)});
  }
}

void CrossingGraph::MarchCell(int pi, int pj, int a, int b) {
  const int k = k_;
  poly_.clear();
  Side(a, b, a + 1, b, b == 0 ? stepS_ : step_);
  Side(a + 1, b, a + 1, b + 1, a == k - 1 ? stepE_ : step_);
  Side(a + 1, b + 1, a, b + 1, b == k - 1 ? stepN_ : step_);
  Side(a, b + 1, a, b, a == 0 ? stepW_ : step_);
  cuts_.clear();
  size_t firstFall = SIZE_MAX;  // the first cut from facing to not facing
  for (size_t q = 0; q < poly_.size(); ++q) {
    const Vertex& va = poly_[q];
    const Vertex& vb = poly_[(q + 1) % poly_.size()];
    if ((va.g > 0.0) == (vb.g > 0.0)) continue;
    if (firstFall == SIZE_MAX && va.g > 0.0) firstFall = cuts_.size();
    cuts_.push_back(Crossing(va, vb));
  }
  if (cuts_.empty()) return;
  // Cuts alternate falls and rises around the polygon. Pairing each fall
  // with the next rise walks around the regions facing away; with four cuts
  // on a square the sign at the centre decides, as in marching squares'
  // saddle case.
  size_t start = firstFall;
  if (cuts_.size() == 4 && poly_.size() == 4) {
    glm::dvec2 c(pi + (a + 0.5) / k, pj + (b + 0.5) / k);
    const bool centre = ContourCosine(s_, camera_, c) > 0.0;
    // Facing centre: the facing corners join, so each region facing away is
    // cut off alone, between a fall and the next rise.
    start = centre ? firstFall : (firstFall + 1) % 4;
  }
  for (size_t q = 0; q + 1 < cuts_.size(); q += 2)
    Connect(cuts_[(start + q) % cuts_.size()], cuts_[(start + q + 1) % cuts_.size()]);
}

void CrossingGraph::Chain(const StyleParams& style, const SurfaceExists& exists, StrokeSet& out) {
  // World points, and whether the surface is drawn there.
  std::vector<glm::dvec3> world(crossUv_.size());
  std::vector<uint8_t> keep(crossUv_.size(), 1);
  for (size_t i = 0; i < crossUv_.size(); ++i) {
    world[i] = s_.Position(crossUv_[i].x, crossUv_[i].y);
    if (exists && !exists(world[i])) keep[i] = 0;
  }
  std::vector<uint8_t> used(crossUv_.size(), 0);
  std::vector<glm::dvec3> chain;
  const float w = static_cast<float>(style.silhouetteWidthPt);
  auto flush = [&] {
    if (chain.size() >= 2) {
      out.Add(StrokeClass::Silhouette, chain, std::vector<float>(chain.size(), w));
      ++stats_.chains;
    }
    chain.clear();
  };
  auto walk = [&](uint32_t start) {
    uint32_t prev = kNone, at = start;
    while (at != kNone && !used[at]) {
      used[at] = 1;
      if (keep[at]) {
        chain.push_back(world[at]);
      } else {
        flush();
      }
      uint32_t next = link_[at][0] != prev ? link_[at][0] : link_[at][1];
      if (next == prev) next = kNone;
      prev = at;
      at = next;
    }
    // A loop closes on its first point.
    if (at == start && keep[start] && chain.size() >= 2) chain.push_back(world[start]);
    flush();
  };
  for (uint32_t i = 0; i < crossUv_.size(); ++i)
    if (!used[i] && (link_[i][0] == kNone || link_[i][1] == kNone)) walk(i);
  for (uint32_t i = 0; i < crossUv_.size(); ++i)
    if (!used[i]) walk(i);
}

}  // namespace

double ContourCosine(const terrain::BSplineSurface& s, const terrain::Camera& camera,
                     glm::dvec2 uv) {
  return CosineAt(s.Evaluate(uv.x, uv.y), camera);
}

void ExtractContourGenerator(const terrain::BSplineSurface& s, const terrain::Camera& camera,
                             const StyleParams& style, const ContourParams& params,
                             const SurfaceExists& exists, StrokeSet& out, ContourStats* statsOut) {
  Timer timer;
  ContourStats stats;
  const CellPlan plan = PlanCells(s, camera, params);
  CrossingGraph graph(s, camera, plan, stats);
  graph.March();
  graph.Chain(style, exists, out);
  stats.seconds = timer.Lap();
  if (statsOut) *statsOut = stats;
}

StrokeSet DropShortPieces(const StrokeSet& set, StrokeClass cls, double minMm) {
  StrokeSet out;
  out.pageWidthMm = set.pageWidthMm;
  out.pageHeightMm = set.pageHeightMm;
  out.strokes.reserve(set.strokes.size());
  out.world.reserve(set.world.size());
  out.page.reserve(set.page.size());
  out.widthPt.reserve(set.widthPt.size());
  for (const StrokeSet::Stroke& st : set.strokes) {
    const uint32_t end = st.first + st.count;
    if (st.cls == cls) {
      double len = 0.0;
      for (uint32_t i = st.first; i + 1 < end; ++i)
        len += glm::distance(set.page[i], set.page[i + 1]);
      if (len < minMm) continue;
    }
    StrokeSet::Stroke copy = st;
    copy.first = static_cast<uint32_t>(out.world.size());
    out.strokes.push_back(copy);
    out.world.insert(out.world.end(), set.world.begin() + st.first, set.world.begin() + end);
    out.page.insert(out.page.end(), set.page.begin() + st.first, set.page.begin() + end);
    out.widthPt.insert(out.widthPt.end(), set.widthPt.begin() + st.first,
                       set.widthPt.begin() + end);
  }
  return out;
}

}  // namespace penrelief::lines
