#include "render/lines/contour_generator.h"

#include <algorithm>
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
  const int PU = s.patchesU(), PV = s.patchesV();
  // Each patch gets its own square grid of k x k cells, k a power of two, so
  // every grid point lies on one lattice of step 1 / kLattice; where a
  // neighbour is finer, a cell's side takes the neighbour's points, and
  // cells become polygons whose shared sides match exactly (no cracks).
  const int kLattice =
      1 << std::clamp(static_cast<int>(std::ceil(std::log2(std::max(1, params.maxCellsPerPatch)))),
                      0, 10);
  double cellPx = params.cellPx;
  std::vector<int> need;
  for (int attempt = 0; attempt < 8; ++attempt) {
    need = PatchNeeds(s, camera, cellPx, kLattice);
    double total = 0;
    for (int& k : need) {
      if (k > 0) k = 1 << static_cast<int>(std::ceil(std::log2(k)));
      total += static_cast<double>(k + 1) * (k + 1);
    }
    if (total <= static_cast<double>(params.maxGridPoints)) break;
    cellPx *= std::sqrt(total / static_cast<double>(params.maxGridPoints)) * 1.05;
  }
  auto kOf = [&](int i, int j) {
    return i < 0 || j < 0 || i >= PU || j >= PV ? 0 : need[static_cast<size_t>(j) * PU + i];
  };
  const uint64_t rowLattice = static_cast<uint64_t>(PU) * kLattice + 1;
  auto latticeId = [&](int64_t lu, int64_t lv) {
    return static_cast<uint64_t>(lv) * rowLattice + static_cast<uint64_t>(lu);
  };

  Marcher marcher(s, camera);
  std::unordered_map<uint64_t, uint32_t> crossingOf;
  std::vector<glm::dvec2> crossUv;
  std::vector<std::array<uint32_t, 2>> link;
  auto connect = [&](uint32_t x, uint32_t y) {
    (link[x][0] == kNone ? link[x][0] : link[x][1]) = y;
    (link[y][0] == kNone ? link[y][0] : link[y][1]) = x;
  };
  // A polygon vertex: lattice position and g there.
  struct Vertex {
    int64_t lu, lv;
    double g;
  };
  auto gAt = [&](int64_t lu, int64_t lv) {
    ++stats.gridPoints;
    return ContourCosine(s, camera,
                         {static_cast<double>(lu) / kLattice, static_cast<double>(lv) / kLattice});
  };
  // The crossing on the polygon side a..b, refined once and shared by the
  // two cells beside it (keyed by its lower end and direction).
  auto crossing = [&](const Vertex& a, const Vertex& b) {
    const bool horizontal = a.lv == b.lv;
    const Vertex& lo = (horizontal ? a.lu < b.lu : a.lv < b.lv) ? a : b;
    uint64_t id = latticeId(lo.lu, lo.lv) * 2 + (horizontal ? 0 : 1);
    auto [it, fresh] = crossingOf.try_emplace(id, static_cast<uint32_t>(crossUv.size()));
    if (fresh) {
      auto uvOf = [&](const Vertex& v) {
        return glm::dvec2(static_cast<double>(v.lu) / kLattice,
                          static_cast<double>(v.lv) / kLattice);
      };
      crossUv.push_back(marcher.Refine(uvOf(a), uvOf(b), a.g, b.g));
      link.push_back({kNone, kNone});
    }
    return it->second;
  };

  std::vector<double> gridU, gridV;
  std::vector<terrain::SurfacePoint> pts;
  std::vector<double> g;
  std::vector<Vertex> poly;
  std::vector<uint32_t> cuts;
  for (int pj = 0; pj < PV; ++pj)
    for (int pi = 0; pi < PU; ++pi) {
      const int k = kOf(pi, pj);
      if (k == 0) continue;
      const int step = kLattice / k;
      gridU.resize(static_cast<size_t>(k) + 1);
      gridV.resize(static_cast<size_t>(k) + 1);
      for (int q = 0; q <= k; ++q) {
        gridU[static_cast<size_t>(q)] = pi + static_cast<double>(q) / k;
        gridV[static_cast<size_t>(q)] = pj + static_cast<double>(q) / k;
      }
      pts.resize(gridU.size() * gridV.size());
      s.EvaluateGrid(gridU, gridV, pts);
      stats.gridPoints += pts.size();
      g.resize(pts.size());
      bool anyPos = false, anyNeg = false;
      for (size_t q = 0; q < pts.size(); ++q) {
        g[q] = CosineAt(pts[q], camera);
        (g[q] > 0.0 ? anyPos : anyNeg) = true;
      }
      // Finer neighbours' points on this patch's sides, lattice step of each side.
      const int stepS = std::min(step, kOf(pi, pj - 1) ? kLattice / kOf(pi, pj - 1) : step);
      const int stepE = std::min(step, kOf(pi + 1, pj) ? kLattice / kOf(pi + 1, pj) : step);
      const int stepN = std::min(step, kOf(pi, pj + 1) ? kLattice / kOf(pi, pj + 1) : step);
      const int stepW = std::min(step, kOf(pi - 1, pj) ? kLattice / kOf(pi - 1, pj) : step);
      // A patch of one sign whose sides have no finer points cannot hold a
      // crossing the marching would see.
      if (!(anyPos && anyNeg) && stepS == step && stepE == step && stepN == step && stepW == step)
        continue;
      const int64_t lu0 = static_cast<int64_t>(pi) * kLattice,
                    lv0 = static_cast<int64_t>(pj) * kLattice;
      auto corner = [&](int a, int b) {
        return Vertex{
            lu0 + a * step, lv0 + b * step,
            g[static_cast<size_t>(b) * (static_cast<size_t>(k) + 1) + static_cast<size_t>(a)]};
      };
      // Appends the side from corner (a0, b0) to (a1, b1) without its end,
      // through the lattice points `sub` apart.
      auto side = [&](int a0, int b0, int a1, int b1, int sub) {
        Vertex from = corner(a0, b0);
        poly.push_back(from);
        if (sub >= step) return;
        const int n = step / sub;
        const int64_t du = (a1 - a0) * sub, dv = (b1 - b0) * sub;
        for (int m = 1; m < n; ++m) {
          int64_t lu = from.lu + m * du, lv = from.lv + m * dv;
          poly.push_back({lu, lv, gAt(lu, lv)});
        }
      };
      for (int b = 0; b < k; ++b)
        for (int a = 0; a < k; ++a) {
          poly.clear();
          side(a, b, a + 1, b, b == 0 ? stepS : step);
          side(a + 1, b, a + 1, b + 1, a == k - 1 ? stepE : step);
          side(a + 1, b + 1, a, b + 1, b == k - 1 ? stepN : step);
          side(a, b + 1, a, b, a == 0 ? stepW : step);
          cuts.clear();
          size_t firstFall = SIZE_MAX;  // the first cut from facing to not facing
          for (size_t q = 0; q < poly.size(); ++q) {
            const Vertex& va = poly[q];
            const Vertex& vb = poly[(q + 1) % poly.size()];
            if ((va.g > 0.0) == (vb.g > 0.0)) continue;
            if (firstFall == SIZE_MAX && va.g > 0.0) firstFall = cuts.size();
            cuts.push_back(crossing(va, vb));
          }
          if (cuts.empty()) continue;
          // Cuts alternate falls and rises around the polygon. Pairing each
          // fall with the next rise walks around the regions facing away;
          // with four cuts on a square the sign at the centre decides, as
          // in marching squares' saddle case.
          size_t start = firstFall;
          if (cuts.size() == 4 && poly.size() == 4) {
            glm::dvec2 c(pi + (a + 0.5) / k, pj + (b + 0.5) / k);
            const bool centre = ContourCosine(s, camera, c) > 0.0;
            // Facing centre: the facing corners join, so each region facing
            // away is cut off alone, between a fall and the next rise.
            start = centre ? firstFall : (firstFall + 1) % 4;
          }
          for (size_t q = 0; q + 1 < cuts.size(); q += 2)
            connect(cuts[(start + q) % cuts.size()], cuts[(start + q + 1) % cuts.size()]);
        }
    }
  stats.crossings = crossUv.size();
  // World points, and whether the surface is drawn there.
  std::vector<glm::dvec3> world(crossUv.size());
  std::vector<uint8_t> keep(crossUv.size(), 1);
  for (size_t i = 0; i < crossUv.size(); ++i) {
    world[i] = s.Position(crossUv[i].x, crossUv[i].y);
    if (exists && !exists(world[i])) keep[i] = 0;
  }

  // Chains: from each end first, then the closed loops.
  std::vector<uint8_t> used(crossUv.size(), 0);
  std::vector<glm::dvec3> chain;
  const float w = static_cast<float>(style.silhouetteWidthPt);
  auto flush = [&] {
    if (chain.size() >= 2) {
      out.Add(StrokeClass::Silhouette, chain, std::vector<float>(chain.size(), w));
      ++stats.chains;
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
      uint32_t next = link[at][0] != prev ? link[at][0] : link[at][1];
      if (next == prev) next = kNone;
      prev = at;
      at = next;
    }
    // A loop closes on its first point.
    if (at == start && keep[start] && chain.size() >= 2) chain.push_back(world[start]);
    flush();
  };
  for (uint32_t i = 0; i < crossUv.size(); ++i)
    if (!used[i] && (link[i][0] == kNone || link[i][1] == kNone)) walk(i);
  for (uint32_t i = 0; i < crossUv.size(); ++i)
    if (!used[i]) walk(i);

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
