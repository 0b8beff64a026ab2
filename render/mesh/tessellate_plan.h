// The planning half of Tessellate (and all of PlanTessellation): each patch's
// measure from its control hull and a 3 x 3 sample of the surface, the
// subdivision counts a measure asks for, and the plan of every patch, with
// far blocks and what nearer terrain hides taken into account.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/big_vector.h"
#include "render/mesh/occluder.h"
#include "render/mesh/tessellate.h"

namespace penrelief::mesh {

constexpr uint32_t kNone = UINT32_MAX;
// A patch whose 3 x 3 samples all face away from the eye by more than this
// (cosine of the angle to the eye ray) is hidden behind its own front side;
// it keeps the error bound but not the facet-size target, so it is coarse.
constexpr double kBackFacingCos = 0.05;
constexpr double kBackFacingEdgeFactor = 4.0;
// Facets thinner than a pixel may be longer than the edge limit, up to this factor.
constexpr double kThinEdgeFactor = 1.5;
// The 3 x 3 curvature estimate misses some variation inside a patch; aim lower.
// The worst seen error stays within 0.97-0.99 of the aim on the wide views
// (sanfranciscos, SainteHelens, bigtujunga, at safety factors of 0.5 to 0.8).
// Where a silhouette crosses a patch its line runs along the facets, so it
// aims lower still.
constexpr double kErrorSafety = 0.7;
constexpr double kFoldErrorSafety = 0.5;
// Frustum culling first tries blocks of this many patches per side.
constexpr int kCullBlock = 8;
// Blocks of up to 2^this patches per side share one quad where that meets the
// facet-size target and the error bound (see MergeLevels in block_layout.cc).
constexpr int kMaxBlockLevel = 6;
// The facet budget, in multiples of the target for the image's pixels (issue 14:
// one absurd elevation must not swamp a render).
constexpr double kBudgetFactor = 4.0;

using PatchPlan = PatchSubdivision;

struct Budget {
  double cellAreaPx;  // target screen area of one sub-cell (two facets)
  double maxEdgePx;
  double maxErrorPx;
  int maxSubdivisions;
  double jitterGrowth;  // how much jitter can stretch a facet edge: 1 + 2 jitter
};

// What planning needs to know of one patch, from its control hull and a 3 x 3
// sample of the surface.
struct PatchMeasure {
  bool culled = true;   // the control hull lies wholly outside one frustum plane
  bool coarse = false;  // back-facing: keep the error bound only
  bool hidden = false;  // wholly behind nearer terrain: one quad is enough
  bool folds = false;   // its samples face both ways: a silhouette crosses it
  double lenU = 0, lenV = 0, area = 0, muu = 0, mvv = 0, muv = 0;  // screen px
  double visibleArea = -1.0;  // the part nearer terrain does not hide; < 0: all of area
};

// The measures of one level's unculled patches (or blocks), in the order
// measured, and where each patch's is: kNone for a culled patch, one in a
// far block, or one never measured. Memory follows what the view sees, not
// the grid's size.
struct SparseMeasures {
  BigVector<uint32_t> index;  // per patch
  BigVector<PatchMeasure> list;
  BigVector<uint32_t> patch;  // per entry of list: its patch

  void Reset(size_t patches) {
    index.assign(patches, kNone);
    list.clear();
    patch.clear();
  }
  void Add(size_t k, const PatchMeasure& m) {
    if (m.culled) return;
    index[k] = static_cast<uint32_t>(list.size());
    list.push_back(m);
    patch.push_back(static_cast<uint32_t>(k));
  }
  const PatchMeasure& At(size_t k) const {
    static const PatchMeasure kCulled;
    return index[k] == kNone ? kCulled : list[index[k]];
  }
};

// A far block: patches (pu, pv) to (pu + size - 1, pv + size - 1) planned as
// one, its cells whole patches or aligned groups of them (see PlanFarBlocks).
struct FarBlock {
  int pu = 0, pv = 0, size = 1;
  PatchPlan plan;
  terrain::Box2 halfBox;  // the control box's screen box at the occluder's resolution
  double nearest = 0.0;
};

// Step 1 of Tessellate and PlanTessellation: plan far blocks, measure each
// other patch, mark what nearer terrain hides, then plan each patch on its own.
struct PatchPlans {
  Budget budget;
  SparseMeasures measures;
  BigVector<PatchPlan> plans;
  std::vector<FarBlock> far;
  BigVector<uint8_t> inFar;  // per patch: 1 where a far block holds it
  OccluderBlocks occluder;   // empty without occlusion culling
};

// Projection with depth clamped to the near plane (perspective), so patches around the eye
// get large (capped) screen sizes instead of infinities.
glm::dvec2 ProjectClamped(const terrain::Camera& cam, const glm::dvec3& p);

// Projected extent, area and screen-space curvature from a 3 x 3 sample grid
// (s[a][b] at u steps a and v steps b of half the span).
void ScreenMetrics(const glm::dvec2 (&s)[3][3], PatchMeasure& m);

// The corners of the bounding box of control nodes i0..i1 x j0..j1.
std::array<glm::dvec3, 8> ControlBox(const terrain::ControlNet& net, int i0, int i1, int j0, int j1,
                                     double zLo, double zHi);

// Where a box lies against the frustum, with a 1 mm margin for rounding:
// wholly more than 1 mm outside one plane, more than 1 mm inside all, or across.
enum class FrustumSide { Outside, Inside, Across };
FrustumSide SideOf(const std::array<glm::dvec3, 8>& corners,
                   const std::array<terrain::Plane, 5>& planes);

// Facing and screen metrics from a 3 x 3 grid of surface points (row by row,
// u fastest): back-facing when all face away from the eye, folding when they
// face both ways. Their positions go to `samples`.
void MeasureSamples(const std::array<terrain::SurfacePoint, 9>& points, const terrain::Camera& cam,
                    PatchMeasure& m, std::array<glm::dvec3, 9>& samples);

// 2 to terrain::NearestPowerOfTwoExponent(x): the facet-size target is a
// mean, so its counts are rounded both ways alike.
int PowerOfTwoNearest(double x);

// Subdivision counts from a measure (see tessellate_plan.cc); `capped` is set
// when a count passed maxSubdivisions, `counts` takes the unrounded counts.
PatchPlan PlanFromMeasure(const PatchMeasure& m, const Budget& budget, bool* capped,
                          glm::dvec2* counts = nullptr);

// Step 1: every patch's plan, far blocks (when `farBlocks`) and the occluder.
PatchPlans MeasureAndPlan(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                          const TessellationParams& params, bool farBlocks,
                          TessellationStats& stats);

// The facet budget: never more than kBudgetFactor times the target facets for
// every pixel of the image; past it every plan is coarsened alike. Returns
// whether it coarsened, filling stats' budget figures.
template <typename Plans, typename PlanOf>
bool ApplyFacetBudget(Plans& items, PlanOf planOf, const TessellationParams& params,
                      const terrain::Camera& camera, TessellationStats& stats) {
  double planned = 0.0;
  for (auto& it : items) planned += 2.0 * planOf(it).nu * planOf(it).nv;
  const double budgetFacets =
      kBudgetFactor * params.facetsPerPixel * camera.width() * camera.height();
  if (planned <= budgetFacets) return false;
  const double f = std::sqrt(budgetFacets / planned);
  for (auto& it : items) {
    PatchPlan& p = planOf(it);
    if (p.nu == 0) continue;
    p.nu = std::max(1, static_cast<int>(p.nu * f));
    p.nv = std::max(1, static_cast<int>(p.nv * f));
  }
  stats.budgetFacets = static_cast<size_t>(budgetFacets);
  stats.plannedFacets = static_cast<size_t>(planned);
  return true;
}

}  // namespace penrelief::mesh
