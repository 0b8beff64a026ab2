#include "render/mesh/block_layout.h"

#include <algorithm>
#include <array>
#include <utility>

namespace penrelief::mesh {
namespace {

// Per level of the bottom-up merge (level 0 the patches), per aligned block
// of 2^level patches: whether it merges into one quad (ok), and whether it
// needs two cells, split at its middle across u (1) or v (2), while its four
// children would each need one, so it replaces their four quads (split).
struct Merges {
  std::vector<BigVector<uint8_t>> ok, split;
};

// The measure of block (i, j) of side s from its own 3 x 3 samples and its
// four children's measures (row width cw): coarse where all are, folding
// where any is, and its curvature per block parameter at least the
// children's, twice as long a step.
PatchMeasure MergedMeasure(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                           const SparseMeasures& children, int cw, int i, int j, int s) {
  bool coarse = true, folds = false;
  double muu = 0, mvv = 0, muv = 0;
  for (int dj = 0; dj < 2; ++dj)
    for (int di = 0; di < 2; ++di) {
      size_t c = static_cast<size_t>(2 * j + dj) * cw + (2 * i + di);
      const PatchMeasure& cm = children.At(c);
      coarse = coarse && (cm.coarse || cm.hidden);
      folds = folds || cm.folds;
      muu = std::max(muu, cm.muu);
      mvv = std::max(mvv, cm.mvv);
      muv = std::max(muv, cm.muv);
    }
  glm::dvec2 sc[3][3];
  for (int b = 0; b < 3; ++b)
    for (int a = 0; a < 3; ++a)
      sc[a][b] =
          ProjectClamped(camera, surface.Evaluate(i * s + 0.5 * s * a, j * s + 0.5 * s * b).p);
  PatchMeasure bm;
  bm.culled = false;
  bm.coarse = coarse;
  bm.folds = folds;
  ScreenMetrics(sc, bm);
  bm.muu = std::max(bm.muu, 4.0 * muu);
  bm.mvv = std::max(bm.mvv, 4.0 * mvv);
  bm.muv = std::max(bm.muv, 4.0 * muv);
  return bm;
}

// Aligned squares of 2^k patches that each need only one quad and that one
// quad would still serve (far field, patches under a pixel, hidden terrain)
// merge, level by level; a block is measured only when its four children
// merged. Consumes the patches' measures.
Merges MergeLevels(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                   const Budget& budget, const BigVector<PatchPlan>& plans, int maxLevel,
                   SparseMeasures&& measures) {
  const int PU = surface.patchesU(), PV = surface.patchesV();
  Merges m;
  m.ok.emplace_back(plans.size());
  m.split.emplace_back();
  for (size_t k = 0; k < plans.size(); ++k) m.ok[0][k] = plans[k].nu == 1 && plans[k].nv == 1;
  SparseMeasures below = std::move(measures);
  for (int level = 1; level <= maxLevel; ++level) {
    const int s = 1 << level, cw = PU >> (level - 1), bw = PU >> level, bh = PV >> level;
    if (bw == 0 || bh == 0) break;
    BigVector<uint8_t>& ok = m.ok.emplace_back(static_cast<size_t>(bw) * bh, 0);
    BigVector<uint8_t>& split = m.split.emplace_back(static_cast<size_t>(bw) * bh, 0);
    const BigVector<uint8_t>& okBelow = m.ok[level - 1];
    SparseMeasures here;
    here.Reset(static_cast<size_t>(bw) * bh);
    bool any = false;
    for (int j = 0; j < bh; ++j)
      for (int i = 0; i < bw; ++i) {
        bool all = true;
        for (int dj = 0; dj < 2; ++dj)
          for (int di = 0; di < 2; ++di)
            all = all && okBelow[static_cast<size_t>(2 * j + dj) * cw + (2 * i + di)];
        if (!all) continue;
        const PatchMeasure bm = MergedMeasure(surface, camera, below, cw, i, j, s);
        bool capped = false;
        const PatchPlan bp = PlanFromMeasure(bm, budget, &capped);
        here.Add(static_cast<size_t>(j) * bw + i, bm);
        if (bp.nu == 1 && bp.nv == 1) {
          ok[static_cast<size_t>(j) * bw + i] = 1;
          any = true;
        } else if (bp.nu + bp.nv == 3) {
          split[static_cast<size_t>(j) * bw + i] = bp.nu == 2 ? 1 : 2;
        }
      }
    below = std::move(here);
    if (!any) break;
  }
  return m;
}

void AddBlock(BlockLayout& L, int pu, int pv, int size, PatchPlan plan) {
  const int id = static_cast<int>(L.blocks.size());
  L.blocks.push_back({pu, pv, size, plan});
  for (int dv = 0; dv < size; ++dv)
    for (int du = 0; du < size; ++du) L.owner[static_cast<size_t>(pv + dv) * L.PU + pu + du] = id;
  for (int b : {pv, pv + size})
    for (int a : {pu, pu + size}) L.corner[L.Node(a, b)] = 1;
}

// Far blocks first: their cells are whole patches, so the nodes between
// them on the block's sides are where its rows and columns meet them.
void AddFarBlocks(BlockLayout& L, const std::vector<FarBlock>& far, TessellationStats& stats) {
  for (const FarBlock& fb : far) {
    AddBlock(L, fb.pu, fb.pv, fb.size, fb.plan);
    stats.patchesMerged += fb.size * fb.size;
    stats.patchesFar += fb.size * fb.size;
    for (int k = 1; k < fb.plan.nu; ++k)
      for (int b : {fb.pv, fb.pv + fb.size})
        L.corner[L.Node(fb.pu + k * fb.size / fb.plan.nu, b)] = 1;
    for (int l = 1; l < fb.plan.nv; ++l)
      for (int a : {fb.pu, fb.pu + fb.size})
        L.corner[L.Node(a, fb.pv + l * fb.size / fb.plan.nv)] = 1;
  }
}

// Merged blocks from the largest level down, each where no larger block
// holds its patches; at each level the one-quad blocks, then the split ones,
// whose middle nodes on the two sides they split between become corners.
void AddMergedBlocks(BlockLayout& L, const Merges& merges, TessellationStats& stats) {
  for (int level = static_cast<int>(merges.ok.size()) - 1; level >= 1; --level) {
    const int s = 1 << level, bw = L.PU >> level, bh = L.PV >> level;
    auto free = [&](int i, int j) {
      return L.owner[static_cast<size_t>(j * s) * L.PU + i * s] < 0;
    };
    for (int j = 0; j < bh; ++j)
      for (int i = 0; i < bw; ++i)
        if (merges.ok[level][static_cast<size_t>(j) * bw + i] && free(i, j)) {
          AddBlock(L, i * s, j * s, s, {1, 1});
          stats.patchesMerged += s * s;
        }
    for (int j = 0; j < bh; ++j)
      for (int i = 0; i < bw; ++i)
        if (const uint8_t across = merges.split[level][static_cast<size_t>(j) * bw + i];
            across && free(i, j)) {
          AddBlock(L, i * s, j * s, s, {across == 1 ? 2 : 1, across == 1 ? 1 : 2});
          const int h = s / 2;
          for (auto [a, b] :
               across == 1
                   ? std::array{std::pair{i * s + h, j * s}, std::pair{i * s + h, j * s + s}}
                   : std::array{std::pair{i * s, j * s + h}, std::pair{i * s + s, j * s + h}})
            L.corner[L.Node(a, b)] = 1;
          stats.patchesMerged += s * s;
        }
  }
}

// Shared edges take the finer neighbour's count, so both sides agree: what a
// block asks of a unit patch edge on its side is a patch's own count, and
// for a merged block none between the nodes it needs.
void CountEdges(BlockLayout& L) {
  auto demand = [&](int pu, int pv, int axis) -> int {
    if (pu < 0 || pv < 0 || pu >= L.PU || pv >= L.PV) return 0;
    const int id = L.owner[static_cast<size_t>(pv) * L.PU + pu];
    if (id < 0) return 0;
    const Block& bk = L.blocks[id];
    return bk.size == 1 ? (axis == 0 ? bk.plan.nu : bk.plan.nv) : 1;
  };
  for (int b = 0; b <= L.PV; ++b)
    for (int a = 0; a < L.PU; ++a)
      L.uEdgeCount[L.UEdge(a, b)] = std::max(demand(a, b - 1, 0), demand(a, b, 0));
  for (int b = 0; b < L.PV; ++b)
    for (int a = 0; a <= L.PU; ++a)
      L.vEdgeCount[L.VEdge(a, b)] = std::max(demand(a - 1, b, 1), demand(a, b, 1));
}

// A block one cell thick, or one quad, whose finer neighbours put points on
// its sides needs none inside: its ground outline is a rectangle, so a strip
// zipped between two opposite sides, or a fan from a corner whose two sides
// hold only their ends, tiles it (the error bound held for the one cell, and
// the extra points lie on the surface). Any other block with a side holding
// more than its two ends gets interior points to zip against.
void ChooseRings(BlockLayout& L, bool rings) {
  for (Block& bk : L.blocks) {
    const bool s = L.SidePoints(bk, 0, bk.pv) > 2, n = L.SidePoints(bk, 0, bk.pv + bk.size) > 2;
    const bool w = L.SidePoints(bk, 1, bk.pu) > 2, e = L.SidePoints(bk, 1, bk.pu + bk.size) > 2;
    const int nu = bk.plan.nu, nv = bk.plan.nv;
    if (nu == 1 && nv == 1 && !s && !n && !w && !e) continue;
    if (rings && nv == 1 && !w && !e) {
      bk.ring = Ring::ZipSouthNorth;
    } else if (rings && nu == 1 && !s && !n) {
      bk.ring = Ring::ZipWestEast;
    } else if (rings && nu == 1 && nv == 1 &&
               ((!s && !w) || (!s && !e) || (!n && !e) || (!n && !w))) {
      bk.ring = Ring::Fan;
      bk.apex = !s && !w ? 0 : !s && !e ? 1 : !n && !e ? 2 : 3;
    } else {
      bk.plan.nu = std::max(nu, 2);
      bk.plan.nv = std::max(nv, 2);
    }
  }
}

}  // namespace

int BlockLayout::SidePoints(const Block& bk, int axis, int fixed) const {
  int n = 1;
  for (int k = 0; k < bk.size; ++k) {
    int a = axis == 0 ? bk.pu + k : fixed, b = axis == 0 ? fixed : bk.pv + k;
    n += (axis == 0 ? uEdgeCount[UEdge(a, b)] : vEdgeCount[VEdge(a, b)]) - 1;
    n += k + 1 < bk.size && CornerAt(axis == 0 ? a + 1 : a, axis == 0 ? b : b + 1) ? 1 : 0;
  }
  return n + 1;
}

BlockLayout LayOutBlocks(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                         const TessellationParams& params, PatchPlans& pp,
                         TessellationStats& stats) {
  BlockLayout L;
  L.PU = surface.patchesU();
  L.PV = surface.patchesV();
  const bool grid = params.topology == Topology::Grid;
  const Merges merges = MergeLevels(surface, camera, pp.budget, pp.plans, grid ? kMaxBlockLevel : 0,
                                    std::move(pp.measures));
  pp.measures = {};
  L.owner.assign(pp.plans.size(), -1);
  L.corner.assign(static_cast<size_t>(L.PU + 1) * (L.PV + 1), 0);
  AddFarBlocks(L, pp.far, stats);
  AddMergedBlocks(L, merges, stats);
  for (int pv = 0; pv < L.PV; ++pv)
    for (int pu = 0; pu < L.PU; ++pu) {
      const size_t pi = static_cast<size_t>(pv) * L.PU + pu;
      if (pp.plans[pi].nu > 0 && L.owner[pi] < 0) AddBlock(L, pu, pv, 1, pp.plans[pi]);
    }
  L.uEdgeCount.assign(static_cast<size_t>(L.PU) * (L.PV + 1), 0);
  L.vEdgeCount.assign(static_cast<size_t>(L.PU + 1) * L.PV, 0);
  ApplyFacetBudget(
      L.blocks, [](Block& bk) -> PatchPlan& { return bk.plan; }, params, camera, stats);
  // Edge counts follow the (possibly coarsened) plans of single patches.
  CountEdges(L);
  ChooseRings(L, grid);
  return L;
}

}  // namespace penrelief::mesh
