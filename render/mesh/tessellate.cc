#include "render/mesh/tessellate.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "core/big_vector.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/timer.h"
#include "render/mesh/raster.h"

namespace penrelief::mesh {
namespace {

constexpr uint32_t kNone = UINT32_MAX;
// A patch whose 3 x 3 samples all face away from the eye by more than this
// (cosine of the angle to the eye ray) is hidden behind its own front side;
// it keeps the error bound but not the facet-size target, so it is coarse.
constexpr double kBackFacingCos = 0.05;
constexpr double kBackFacingEdgeFactor = 4.0;
// Facets thinner than a pixel may be longer than the edge limit, up to this factor.
constexpr double kThinEdgeFactor = 1.5;
// Meshes larger than this are refused (indices are 32-bit; memory ~150 B a vertex).
constexpr size_t kMaxVertices = 120'000'000;
// Occlusion: blocks of this many pixels per side (even), and the factor on the
// control-net bound of how far the surface dips below its sample facets.
constexpr int kOccluderBlock = 4;
constexpr double kOccluderSafety = 2.0;
constexpr size_t kOccluderPart = 1 << 18;
// Patches of at least this screen area (px^2) that nearer terrain hides in
// part get facets for their seen share only, measured over kPartialSide^2 pieces.
constexpr double kPartialMinAreaPx = 32.0;
constexpr int kPartialSide = 4;
// A quad's diagonal is overruled when its smaller facet has less than this
// share of the other diagonal's smaller facet.
constexpr double kSliver = 0.25;
// A quad bends when its two splits' fold cosines differ by more than this.
// Measured on Figure 13 (1 - cosine of the fold): 0 (always the flattest
// split) skews drainage 2.3 degrees and unbalances diagonals to 0.55; never
// (always the checkerboard) zigzags silhouettes, 26% longer; 1e-5 keeps
// silhouettes within 1.5% of the flattest-split length with 0.514 balance
// and a 1.6 degree skew.
constexpr double kBend = 1e-5;
// The 3 x 3 curvature estimate misses some variation inside a patch; aim lower.
constexpr double kErrorSafety = 0.5;
// Frustum culling first tries blocks of this many patches per side.
constexpr int kCullBlock = 8;
// Blocks of up to 2^this patches per side share one quad where that meets the
// facet-size target and the error bound (see Tessellate, step 2).
constexpr int kMaxBlockLevel = 6;
// Far blocks: aligned squares of 2^k patches (kFarMinLevel <= k <=
// kMaxBlockLevel) planned as one, without measuring their patches, where a
// bound from the control net shows cells of at least a patch meet the error
// bound (see PlanFarBlocks). Blocks this many patches from the grid's edge
// or nearer are left to the patches (the clamped ends bend x and y too).
constexpr int kFarMinLevel = 1;
constexpr int kFarEdgeMargin = 3;
// A far block is kept when its cells hold at least this many patches on
// average; else its quarters, planned on their own, fit the view better.
constexpr int kFarPatchesPerCell = 4;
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

// Projection with depth clamped to the near plane, so patches around the eye
// get large (capped) screen sizes instead of infinities.
glm::dvec2 ProjectClamped(const terrain::Camera& cam, const glm::dvec3& p) {
  glm::dvec3 d = p - cam.eye();
  double z = std::max(glm::dot(d, cam.forward()), cam.nearM());
  return {cam.width() / 2.0 + cam.focalPx() * glm::dot(d, cam.right()) / z,
          cam.height() / 2.0 - cam.focalPx() * glm::dot(d, cam.up()) / z};
}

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

// Projected extent, area and screen-space curvature from a 3 x 3 sample grid
// (s[a][b] at u steps a and v steps b of half the span).
void ScreenMetrics(const glm::dvec2 (&s)[3][3], PatchMeasure& m) {
  for (int k = 0; k < 3; ++k) {
    m.lenU = std::max(m.lenU, glm::length(s[1][k] - s[0][k]) + glm::length(s[2][k] - s[1][k]));
    m.lenV = std::max(m.lenV, glm::length(s[k][1] - s[k][0]) + glm::length(s[k][2] - s[k][1]));
    m.muu = std::max(m.muu, 4.0 * glm::length(s[0][k] - 2.0 * s[1][k] + s[2][k]));
    m.mvv = std::max(m.mvv, 4.0 * glm::length(s[k][0] - 2.0 * s[k][1] + s[k][2]));
  }
  m.muv = glm::length(s[2][2] - s[2][0] - s[0][2] + s[0][0]);
  for (int b = 0; b < 2; ++b)
    for (int a = 0; a < 2; ++a) {
      glm::dvec2 d1 = s[a + 1][b + 1] - s[a][b], d2 = s[a][b + 1] - s[a + 1][b];
      m.area += 0.5 * std::abs(d1.x * d2.y - d1.y * d2.x);
    }
}

// The corners of the bounding box of control nodes i0..i1 x j0..j1.
std::array<glm::dvec3, 8> ControlBox(const terrain::ControlNet& net, int i0, int i1, int j0, int j1,
                                     double zLo, double zHi) {
  std::array<glm::dvec3, 8> corners;
  for (int c = 0; c < 8; ++c)
    corners[c] = {net.xs[c & 1 ? i1 : i0], net.ys[c & 2 ? j1 : j0], c & 4 ? zHi : zLo};
  return corners;
}

// Where a box lies against the frustum, with a 1 mm margin for rounding:
// wholly more than 1 mm outside one plane, more than 1 mm inside all, or across.
enum class FrustumSide { Outside, Inside, Across };
FrustumSide SideOf(const std::array<glm::dvec3, 8>& corners,
                   const std::array<terrain::Plane, 5>& planes) {
  bool inside = true;
  for (const terrain::Plane& plane : planes) {
    int out = 0, in = 0;
    for (const glm::dvec3& c : corners) {
      const double d = plane.Distance(c);
      out += d < -1e-3;
      in += d >= 1e-3;
    }
    if (out == 8) return FrustumSide::Outside;
    inside = inside && in == 8;
  }
  return inside ? FrustumSide::Inside : FrustumSide::Across;
}

// The occluder's share of one patch: its 3 x 3 sample facets, lowered so the
// surface lies above them (see MarkOccluded).
void AddOccluderFacets(const std::array<glm::dvec3, 9>& samples, double zBelow,
                       SurfaceMesh& occluder) {
  uint32_t base = static_cast<uint32_t>(occluder.positions.size());
  for (const glm::dvec3& p : samples) occluder.positions.push_back(p - glm::dvec3(0, 0, zBelow));
  for (uint32_t b = 0; b < 2; ++b)
    for (uint32_t a = 0; a < 2; ++a) {
      uint32_t i = base + b * 3 + a;
      occluder.triangles.push_back({i, i + 1, i + 4});
      occluder.triangles.push_back({i, i + 4, i + 3});
    }
}

// Facing and screen metrics from a 3 x 3 grid of surface points (row by row,
// u fastest): back-facing when all face away from the eye, folding when they
// face both ways. Their positions go to `samples`.
void MeasureSamples(const std::array<terrain::SurfacePoint, 9>& points, const terrain::Camera& cam,
                    PatchMeasure& m, std::array<glm::dvec3, 9>& samples) {
  glm::dvec2 s[3][3];
  bool backFacing = true, frontFacing = true;
  for (int b = 0; b < 3; ++b)
    for (int a = 0; a < 3; ++a) {
      const terrain::SurfacePoint& sp = points[b * 3 + a];
      samples[b * 3 + a] = sp.p;
      s[a][b] = ProjectClamped(cam, sp.p);
      glm::dvec3 toEye = cam.eye() - sp.p;
      double len = glm::length(toEye);
      if (!(len > 0 && glm::dot(sp.normal, toEye) < -kBackFacingCos * len)) backFacing = false;
      if (!(glm::dot(sp.normal, toEye) > 0.0)) frontFacing = false;
    }
  m.coarse = backFacing;
  m.folds = !backFacing && !frontFacing;
  ScreenMetrics(s, m);
}

// Measures patch (pu, pv): culled when its control hull lies wholly outside one
// frustum plane (the convex hull property guarantees the patch does too);
// back-facing when all its samples face away from the eye; and its projected
// extent, area and screen-space curvature (second differences of the samples).
// Appends the patch's occluder facets when `occluder` is given.
// `bu` and `bv` are the cubic bases at the patch's parameter steps 0, 1/2, 1
// (CubicBasis at pu + a / 2 and pv + b / 2), computed once per row and column.
PatchMeasure MeasurePatch(const terrain::BSplineSurface& surface, const terrain::Camera& cam,
                          const std::array<terrain::Plane, 5>& planes, int pu, int pv,
                          const std::array<terrain::SpanBasis, 3>& bu,
                          const std::array<terrain::SpanBasis, 3>& bv, SurfaceMesh* occluder) {
  PatchMeasure m;
  std::array<glm::dvec3, 16> hull = surface.PatchHull(pu, pv);
  for (const terrain::Plane& plane : planes) {
    bool allOutside = true;
    for (const glm::dvec3& p : hull)
      if (plane.Distance(p) >= 0.0) {
        allOutside = false;
        break;
      }
    if (allOutside) return m;
  }
  m.culled = false;
  std::array<terrain::SurfacePoint, 9> points;
  for (int b = 0; b < 3; ++b)
    for (int a = 0; a < 3; ++a) points[b * 3 + a] = surface.Combine(bu[a], bv[b]);
  std::array<glm::dvec3, 9> samples;
  MeasureSamples(points, cam, m, samples);
  // Second differences of the control heights bound z's second derivatives
  // (for uniform knots exactly; kOccluderSafety covers the clamped ends), and
  // with them how far the surface can dip below facets through the samples.
  double duu = 0, dvv = 0, duv = 0;
  for (int r = 0; r < 4; ++r)
    for (int c = 1; c < 3; ++c) {
      duu = std::max(
          duu, std::abs(hull[r * 4 + c - 1].z - 2 * hull[r * 4 + c].z + hull[r * 4 + c + 1].z));
      dvv = std::max(
          dvv, std::abs(hull[(c - 1) * 4 + r].z - 2 * hull[c * 4 + r].z + hull[(c + 1) * 4 + r].z));
    }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      duv = std::max(duv, std::abs(hull[(r + 1) * 4 + c + 1].z - hull[(r + 1) * 4 + c].z -
                                   hull[r * 4 + c + 1].z + hull[r * 4 + c].z));
  if (occluder)
    AddOccluderFacets(samples, kOccluderSafety * 0.25 * 0.25 / 2.0 * (duu + 2 * duv + dvv),
                      *occluder);
  return m;
}

// The integer nearest x (at least 1) on a log scale: n when x < sqrt(n (n + 1)).
int CountNearest(double x) {
  const double n = std::floor(std::max(x, 1.0));
  return static_cast<int>(x * x < n * (n + 1.0) ? n : n + 1.0);
}

// The power of two nearest x (at least 1), on a log scale: the facet-size
// target is a mean, so its counts are rounded both ways alike.
int PowerOfTwoNearest(double x) {
  return 1 << static_cast<int>(std::lround(std::log2(std::max(x, 1.0))));
}

// Subdivision counts from a measure: enough sub-cells for the projected area
// at the target facet size, shaped to the projected aspect, with edges no
// longer than maxEdgePx, and fine enough that the screen-space curvature keeps
// linear interpolation within maxErrorPx. Coarse (back-facing or hidden)
// patches only need the error bound.
PatchPlan PlanFromMeasure(const PatchMeasure& m, const Budget& budget, bool* capped,
                          glm::dvec2* counts = nullptr) {
  if (m.culled) return {};
  // Its control hull lies behind nearer terrain, so do all its facets, however coarse.
  if (m.hidden) return {1, 1};
  double nu = 1.0, nv = 1.0;
  double cells = (m.visibleArea >= 0.0 ? m.visibleArea : m.area) / budget.cellAreaPx;
  const double maxEdge = m.coarse ? kBackFacingEdgeFactor * budget.maxEdgePx : budget.maxEdgePx;
  if (!m.coarse && m.lenU > 1e-9 && m.lenV > 1e-9 && cells > 0.0) {
    double aspect = m.lenU / m.lenV;
    nu = std::sqrt(cells * aspect);
    nv = std::sqrt(cells / aspect);
    // A patch thinner on screen than one sub-cell is one strip of cells, not more.
    if (nv < 1.0) nu = std::max(1.0, cells), nv = 1.0;
    if (nu < 1.0) nv = std::max(1.0, cells), nu = 1.0;
  }
  // The edge limit is for facets at least a pixel across. Cells thinner than
  // that on screen at the facet-size target (a cell's area over its longest
  // side: at grazing angles u and v can both run nearly along the screen, so
  // even a large patch is cut into slivers) may have edges as much longer as
  // they are thinner, up to kThinEdgeFactor.
  // Thinner still (a grazing far field), the limit stretches so that a cell
  // is no smaller than the facet-size target: the edge limit never asks for
  // more than about one facet per pixel there.
  const double longest = std::max(m.lenU / nu, m.lenV / nv);
  const double thin = longest > 1e-12 ? std::clamp(m.area / (nu * nv) / longest, 1e-6, 1.0) : 1.0;
  const double bounded = std::min(1.0 / thin, kThinEdgeFactor);
  const double stretch =
      m.folds ? bounded : std::max(bounded, budget.cellAreaPx / (thin * maxEdge));
  const double areaU = nu, areaV = nv;
  const double edgeU = m.lenU / (stretch * maxEdge), edgeV = m.lenV / (stretch * maxEdge);
  nu = std::max({nu, edgeU, 1.0});
  nv = std::max({nv, edgeV, 1.0});
  auto errorAt = [&](double cu, double cv, double growth) {
    const double hu = growth / cu, hv = growth / cv;
    return (m.muu * hu * hu + 2.0 * m.muv * hu * hv + m.mvv * hv * hv) / 8.0;
  };
  // One quad has no jittered points inside: its facets are the cell's own.
  auto planError = [&](double cu, double cv) {
    const bool oneQuad = cu <= 1.0 + 1e-9 && cv <= 1.0 + 1e-9;
    return errorAt(cu, cv, oneQuad ? 1.0 : budget.jitterGrowth);
  };
  const double target = budget.maxErrorPx * kErrorSafety;
  const bool errorBound = planError(nu, nv) > target;
  if (errorBound) {
    const double k = std::sqrt(errorAt(nu, nv, budget.jitterGrowth) / target);
    nu *= k;
    nv *= k;
  }
  PatchPlan plan;
  const double cap = budget.maxSubdivisions;
  if (nu > cap || nv > cap) *capped = true;
  if (counts) *counts = {nu, nv};
  auto up = [&](double n) { return static_cast<int>(std::ceil(std::min(n, cap) - 1e-9)); };
  plan.nu = up(nu);
  plan.nv = up(nv);
  // The facet-size target is a mean, so the counts it alone sets are rounded
  // to the nearest on a log scale, as far blocks round theirs (rounding up
  // gave N57E011 1.32 facets per covered pixel in its 3-10 km band). The
  // edge limit and the error bound are still met: they round up.
  if (!errorBound) {
    const PatchPlan nearest{std::max(CountNearest(std::min(areaU, cap)), up(edgeU)),
                            std::max(CountNearest(std::min(areaV, cap)), up(edgeV))};
    if (planError(nearest.nu, nearest.nv) <= target) plan = nearest;
  }
  return plan;
}

// The share of patch (pu, pv)'s screen area that nearer terrain does not
// hide, over kPartialSide x kPartialSide pieces between surface samples: a
// piece is hidden when every occluder block under its samples' screen box is
// nearer than its nearest sample. An estimate for the facet density only
// (the error bound still holds over the whole patch); pieces off the image
// count as seen, since facets there are culled later anyway.
double VisibleShare(const terrain::BSplineSurface& surface, int pu, int pv, double nearM,
                    const terrain::Camera& halfCam, const std::vector<float>& farthest, int bw,
                    int bh) {
  const int samplesPerBlock = kOccluderBlock / 2;
  constexpr int n = kPartialSide + 1;
  glm::dvec2 px[n][n];
  double depth[n][n];
  for (int b = 0; b < n; ++b)
    for (int a = 0; a < n; ++a) {
      terrain::ScreenPoint sp = halfCam.Project(surface.Position(
          pu + static_cast<double>(a) / kPartialSide, pv + static_cast<double>(b) / kPartialSide));
      if (!(sp.depth > nearM)) return 1.0;
      px[a][b] = sp.px;
      depth[a][b] = sp.depth;
    }
  double total = 0.0, seen = 0.0;
  for (int b = 0; b < kPartialSide; ++b)
    for (int a = 0; a < kPartialSide; ++a) {
      const glm::dvec2 d1 = px[a + 1][b + 1] - px[a][b], d2 = px[a][b + 1] - px[a + 1][b];
      const double area = 0.5 * std::abs(d1.x * d2.y - d1.y * d2.x);
      total += area;
      terrain::Box2 box;
      double nearest = std::numeric_limits<double>::infinity();
      for (int db = 0; db < 2; ++db)
        for (int da = 0; da < 2; ++da) {
          box.Extend(px[a + da][b + db]);
          nearest = std::min(nearest, depth[a + da][b + db]);
        }
      auto block = [&](double sample) {
        return static_cast<int>(std::floor(std::clamp(sample, -8.0, 1e8))) / samplesPerBlock;
      };
      int x0 = block(box.min.x), y0 = block(box.min.y);
      int x1 = block(box.max.x), y1 = block(box.max.y);
      if (box.min.x < 0 || box.min.y < 0 || x1 >= bw || y1 >= bh) {
        seen += area;
        continue;
      }
      const double need = (1.0 + 1e-6) / nearest;
      bool hidden = true;
      for (int y = y0; y <= y1 && hidden; ++y)
        for (int x = x0; x <= x1 && hidden; ++x)
          hidden = farthest[static_cast<size_t>(y) * bw + x] > need;
      if (!hidden) seen += area;
    }
  return total > 0.0 ? seen / total : 1.0;
}

// The occluder reduced to blocks of kOccluderBlock x kOccluderBlock pixels,
// each holding the farthest occluder sample in it (as inverse depth; 0 where
// any sample misses). Hides(box, nearest) holds when every block under a
// screen box (half-resolution samples), and one more all round for safety,
// holds an occluder nearer than `nearest`: then the surface hides all of it.
struct OccluderBlocks {
  int side = kOccluderBlock / 2;  // half-resolution samples per block side
  int bw = 0, bh = 0;
  std::vector<float> farthest;

  int BlockOf(double sample) const {
    return static_cast<int>(std::floor(std::clamp(sample, -8.0, 1e8))) / side;
  }
  // With `wholly`, a box that reaches off the image is never hidden (the
  // occluder says nothing there); without, only its part on the image counts.
  bool Hides(const terrain::Box2& box, double nearest, bool wholly) const {
    if (farthest.empty()) return false;
    int x0 = BlockOf(box.min.x) - 1, y0 = BlockOf(box.min.y) - 1;
    int x1 = BlockOf(box.max.x) + 1, y1 = BlockOf(box.max.y) + 1;
    if (wholly && (x0 < 0 || y0 < 0 || x1 >= bw || y1 >= bh)) return false;
    x0 = std::max(0, x0), y0 = std::max(0, y0), x1 = std::min(bw - 1, x1),
    y1 = std::min(bh - 1, y1);
    if (x0 > x1 || y0 > y1) return false;
    const double need = (1.0 + 1e-6) / nearest;  // occluder inverse depth must exceed this
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        if (!(farthest[static_cast<size_t>(y) * bw + x] > need)) return false;
    return true;
  }
};

OccluderBlocks BlocksOf(const DepthRaster& r, int samplesPerBlock) {
  OccluderBlocks ob;
  ob.side = samplesPerBlock;
  ob.bw = (r.width + samplesPerBlock - 1) / samplesPerBlock;
  ob.bh = (r.height + samplesPerBlock - 1) / samplesPerBlock;
  ob.farthest.assign(static_cast<size_t>(ob.bw) * ob.bh, std::numeric_limits<float>::max());
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      float& f =
          ob.farthest[static_cast<size_t>(y / samplesPerBlock) * ob.bw + x / samplesPerBlock];
      f = std::min(f, r.invDepth[r.Index(x, y)]);
    }
  return ob;
}

// Marks front-facing patches that nearer terrain hides as coarse. The
// occluder is every unculled patch's sample facets lowered by its zBelow, so
// it lies under the true surface and hides nothing the surface does not (a
// ray from above that passes under it passes under the surface). It is
// rasterized at half the image resolution and reduced to OccluderBlocks; a
// patch is hidden when the blocks under its control hull's screen box hide it.
// Returns the number of patches marked.
int MarkOccluded(SparseMeasures& measures, int PU, const terrain::BSplineSurface& surface,
                 const terrain::Camera& cam, const terrain::Camera& halfCam,
                 const OccluderBlocks& ob) {
  int marked = 0;
  for (size_t e = 0; e < measures.list.size(); ++e) {
    PatchMeasure& m = measures.list[e];
    const size_t k = measures.patch[e];
    if (m.culled || m.coarse || m.hidden) continue;
    std::array<glm::dvec3, 16> hull =
        surface.PatchHull(static_cast<int>(k % static_cast<size_t>(PU)),
                          static_cast<int>(k / static_cast<size_t>(PU)));
    double nearest = std::numeric_limits<double>::infinity();
    terrain::Box2 box;
    bool usable = true;
    for (const glm::dvec3& p : hull) {
      terrain::ScreenPoint sp = halfCam.Project(p);
      if (!(sp.depth > cam.nearM())) {
        usable = false;
        break;
      }
      nearest = std::min(nearest, sp.depth);
      box.Extend(sp.px);
    }
    if (!usable) continue;
    if (ob.Hides(box, nearest, false)) {
      m.hidden = true;
      ++marked;
    } else if (m.area >= kPartialMinAreaPx) {
      m.visibleArea = m.area * VisibleShare(surface, static_cast<int>(k % static_cast<size_t>(PU)),
                                            static_cast<int>(k / static_cast<size_t>(PU)),
                                            cam.nearM(), halfCam, ob.farthest, ob.bw, ob.bh);
    }
  }
  return marked;
}

// Deterministic hash of a key to two values in [-1, 1), for sample jitter.
glm::dvec2 JitterOf(uint64_t key) {
  auto mix = [](uint64_t x) {
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdull;
    x ^= x >> 33;
    x *= 0xc4ceb9fe1a85ec53ull;
    x ^= x >> 33;
    return x;
  };
  uint64_t a = mix(key * 0x9e3779b97f4a7c15ull + 1), b = mix(a ^ 0x632be59bd9b4e019ull);
  auto unit = [](uint64_t x) {
    return static_cast<double>(x >> 11) / static_cast<double>(1ull << 52) - 1.0;
  };
  return {unit(a), unit(b)};
}

uint64_t JitterKey(uint64_t kind, uint64_t index, uint64_t k, uint64_t l) {
  return (((kind * 0x100000001b3ull + index) * 0x100000001b3ull + k) * 0x100000001b3ull) + l;
}

class MeshBuilder {
 public:
  MeshBuilder(SurfaceMesh& mesh) : mesh_(mesh) {}

  uint32_t Add(const terrain::SurfacePoint& sp, double u, double v) {
    mesh_.positions.push_back(sp.p);
    mesh_.normals.push_back(glm::vec3(sp.normal));
    mesh_.uvs.push_back({u, v});
    return static_cast<uint32_t>(mesh_.positions.size() - 1);
  }

  // Moves vertex `id` to a new surface point.
  void Set(uint32_t id, const terrain::SurfacePoint& sp, double u, double v) {
    mesh_.positions[id] = sp.p;
    mesh_.normals[id] = glm::vec3(sp.normal);
    mesh_.uvs[id] = {u, v};
  }

  // True when the facets from `first` on cover the patch outline (its four
  // sides, each from its low to its high end) exactly once on the ground:
  // their areas sum to the outline's, which any overlap exceeds.
  bool TilesOutline(size_t first, std::span<const uint32_t> south, std::span<const uint32_t> east,
                    std::span<const uint32_t> north, std::span<const uint32_t> west) const {
    double facets = 0.0;
    for (size_t f = first; f < mesh_.triangles.size(); ++f) {
      const auto& t = mesh_.triangles[f];
      facets += std::abs(GroundArea(t[0], t[1], t[2]));
    }
    // Shoelace over the outline, counter-clockwise: south, east, north back, west back.
    std::vector<uint32_t> ring(south.begin(), south.end() - 1);
    ring.insert(ring.end(), east.begin(), east.end() - 1);
    ring.insert(ring.end(), north.rbegin(), north.rend() - 1);
    ring.insert(ring.end(), west.rbegin(), west.rend() - 1);
    double outline = 0.0;
    for (size_t i = 0; i < ring.size(); ++i) {
      const glm::dvec3 &a = mesh_.positions[ring[i]],
                       &b = mesh_.positions[ring[(i + 1) % ring.size()]];
      outline += a.x * b.y - a.y * b.x;
    }
    return std::abs(facets - outline) <= 1e-9 * std::abs(outline);
  }

  // Emits a facet counter-clockwise seen from above.
  void Tri(uint32_t a, uint32_t b, uint32_t c) {
    if (GroundArea(a, b, c) < 0) std::swap(b, c);
    mesh_.triangles.push_back({a, b, c});
  }

  // Cosine of the angle between the normals of facets p and q.
  double FoldCosine(uint32_t p0, uint32_t p1, uint32_t p2, uint32_t q0, uint32_t q1,
                    uint32_t q2) const {
    const auto& P = mesh_.positions;
    glm::dvec3 n1 = glm::cross(P[p1] - P[p0], P[p2] - P[p0]);
    glm::dvec3 n2 = glm::cross(P[q1] - P[q0], P[q2] - P[q0]);
    double l = glm::length(n1) * glm::length(n2);
    return l > 0 ? glm::dot(n1, n2) / l : 1.0;
  }

  // Splits the quad a b c d (cyclic order). Where the surface bends across
  // it, along the bend: the split whose facets are flattest (Dyn, Levin and
  // Rippa 1990), which keeps silhouettes and channels straight; elsewhere
  // along the diagonal given by `parity`, which callers alternate in a
  // checkerboard, so diagonals lean both ways equally. Jitter can make a quad
  // non-convex or make a diagonal cut a sliver; then the other one is taken.
  void Quad(uint32_t a, uint32_t b, uint32_t c, uint32_t d, int parity) {
    // Signed areas on the ground plane; callers pass quads in either winding.
    auto area = [&](uint32_t p, uint32_t q, uint32_t r) { return GroundArea(p, q, r); };
    const double winding = area(a, b, c) + area(a, c, d) > 0 ? 1.0 : -1.0;
    // The smaller facet of a split, or a negative value when a facet folds over.
    auto smaller = [&](double x, double y) { return std::min(x * winding, y * winding); };
    const double ac = smaller(area(a, b, c), area(a, c, d));
    const double bd = smaller(area(a, b, d), area(b, c, d));
    bool useAC = (parity & 1) == 0;
    // Where the surface bends across the quad, split along the bend (the
    // flatter pair of facets); elsewhere keep the checkerboard.
    const double foldAC = FoldCosine(a, b, c, a, c, d), foldBD = FoldCosine(a, b, d, b, c, d);
    if (std::abs(foldAC - foldBD) > kBend) useAC = foldAC > foldBD;
    if (useAC && ac < kSliver * bd)
      useAC = false;
    else if (!useAC && bd < kSliver * ac)
      useAC = true;
    if (useAC) {
      Tri(a, b, c);
      Tri(a, c, d);
    } else {
      Tri(a, b, d);
      Tri(b, c, d);
    }
  }

  // Triangulates the strip between a patch edge (outer, its points in order)
  // and the facing row of interior points (inner, in the same direction),
  // merging the two rows by their actual coordinate along the edge (`axis` 0:
  // u, 1: v), so every facet keeps its winding even with jittered points.
  // Where both rows step together (unjittered grids) the strip is a quad;
  // elsewhere fans absorb the finer side's extra points.
  void Zip(std::span<const uint32_t> outer, std::span<const uint32_t> inner, int axis, int parity) {
    const long E = static_cast<long>(outer.size()) - 1;
    const long K = static_cast<long>(inner.size());
    auto along = [&](uint32_t v) { return mesh_.uvs[v][axis]; };
    long m = 0, k = 0;
    while (m < E || k < K - 1) {
      if (m == E) {
        Tri(outer[m], inner[k + 1], inner[k]);
        ++k;
      } else if (k == K - 1) {
        Tri(outer[m], outer[m + 1], inner[k]);
        ++m;
      } else {
        double a = along(outer[m + 1]), b = along(inner[k + 1]);
        if (std::abs(a - b) <= 1e-12) {
          Quad(outer[m], outer[m + 1], inner[k + 1], inner[k], parity + static_cast<int>(m));
          ++m;
          ++k;
        } else if (a < b) {
          Tri(outer[m], outer[m + 1], inner[k]);
          ++m;
        } else {
          Tri(outer[m], inner[k + 1], inner[k]);
          ++k;
        }
      }
    }
  }

  // Twice the signed area of triangle a b c on the ground plane.
  double GroundArea(uint32_t a, uint32_t b, uint32_t c) const {
    const glm::dvec3 &P = mesh_.positions[a], &Q = mesh_.positions[b], &R = mesh_.positions[c];
    return (Q.x - P.x) * (R.y - P.y) - (Q.y - P.y) * (R.x - P.x);
  }

 private:
  SurfaceMesh& mesh_;
};

// The occluder's camera: the same frustum at half the image resolution.
terrain::Camera HalfCamera(const terrain::Camera& camera) {
  terrain::ViewParams half = camera.params();
  half.widthPx = std::max(1, half.widthPx / 2);
  half.heightPx = std::max(1, half.heightPx / 2);
  return terrain::Camera(half, camera.originXY());
}

// A far block: patches (pu, pv) to (pu + size - 1, pv + size - 1) planned as
// one, its cells whole patches or aligned groups of them.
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

// Whether every cell of a far block's plan keeps its facets within `limitM`
// of the surface, in z. Away from the clamped ends the surface over a cell is
// a convex combination of the control points around it with x and y linear,
// so it lies within d of any plane that its control points lie within d of;
// so does every facet with its corners on that stretch of surface, however
// the cell is split, zipped to finer neighbours or jittered (the stretch
// reaches `jitter` of a cell further). The facets are then within 2 d of it.
bool CellsWithin(const terrain::ControlNet& net, int pu, int pv, int s, const PatchPlan& plan,
                 double jitter, double limitM) {
  const int mu = s / plan.nu, mv = s / plan.nv;
  const int ext = static_cast<int>(std::ceil(jitter * std::min(mu, mv)));
  const int nx = net.nx(), ny = net.ny();
  for (int cj = 0; cj < plan.nv; ++cj)
    for (int ci = 0; ci < plan.nu; ++ci) {
      const int i0 = std::max(0, pu + ci * mu - ext);
      const int i1 = std::min(nx - 1, pu + (ci + 1) * mu + 2 + ext);
      const int j0 = std::max(0, pv + cj * mv - ext);
      const int j1 = std::min(ny - 1, pv + (cj + 1) * mv + 2 + ext);
      // Least-squares plane z = a + b x + c y over the cell's control points,
      // x and y about their middle.
      const double xm = 0.5 * (net.xs[i0] + net.xs[i1]), ym = 0.5 * (net.ys[j0] + net.ys[j1]);
      double n = 0, sz = 0, sxz = 0, syz = 0, sxx = 0, syy = 0, sx = 0, sy = 0;
      for (int j = j0; j <= j1; ++j) {
        const double y = net.ys[j] - ym;
        const double* row = &net.z[static_cast<size_t>(j) * nx];
        for (int i = i0; i <= i1; ++i) {
          const double x = net.xs[i] - xm, z = row[i];
          n += 1;
          sz += z;
          sx += x;
          sy += y;
          sxz += x * z;
          syz += y * z;
          sxx += x * x;
          syy += y * y;
        }
      }
      // The nodes form a full rectangle, so x and y are uncorrelated.
      const double vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
      const double b = vx > 0 ? (sxz - sx * sz / n) / vx : 0.0;
      const double c = vy > 0 ? (syz - sy * sz / n) / vy : 0.0;
      const double a = (sz - b * sx - c * sy) / n;
      for (int j = j0; j <= j1; ++j) {
        const double y = net.ys[j] - ym;
        const double* row = &net.z[static_cast<size_t>(j) * nx];
        for (int i = i0; i <= i1; ++i)
          if (std::abs(row[i] - (a + b * (net.xs[i] - xm) + c * y)) > limitM) return false;
      }
    }
  return true;
}

// Plans far blocks top-down from blocks of 2^kMaxBlockLevel patches: a block
// wholly inside the frustum is planned from its 3 x 3 samples like a patch,
// with its curvature at least a bound from the control net (the surface's
// x and y are linear in u and v away from the clamped ends, so a facet leaves
// it only in z, by at most the second differences of the control heights,
// seen at the nearest corner of its control box), its counts rounded up to
// powers of two so cells are whole patches; it is kept when those counts are
// at most its size, else its four quarters are tried, down to kFarMinLevel.
// Appends each block's sample facets to `occluder`, lowered as in MeasurePatch.
void PlanFarBlocks(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                   const std::array<terrain::Plane, 5>& planes, const terrain::Camera& halfCam,
                   const Budget& budget, int threads, DepthRaster* occluder, PatchPlans& out) {
  // Each chunk of top blocks gathers its own blocks and occluder facets.
  struct Gathered {
    std::vector<FarBlock> far;
    SurfaceMesh occluder;
  };
  const terrain::ControlNet& net = surface.net();
  const int PU = surface.patchesU(), PV = surface.patchesV();
  const int nx = net.nx();
  // How far on screen a vertical step of one metre can move a point in the
  // image, over PxPerMetre at its depth (in perspective the step also moves
  // the depth, by up to the image's half-widths over the focal length).
  const glm::dvec3 &fw = camera.forward(), &rt = camera.right(), &up = camera.up();
  const double tx = camera.orthographic() ? 0.0 : 0.5 * camera.width() / camera.focalPx(),
               ty = camera.orthographic() ? 0.0 : 0.5 * camera.height() / camera.focalPx();
  const double lift =
      std::hypot(std::abs(rt.z) + tx * std::abs(fw.z), std::abs(up.z) + ty * std::abs(fw.z));
  const double jitter = 0.5 * (budget.jitterGrowth - 1.0);
  auto tryBlock = [&](auto& self, Gathered& got, int pu, int pv, int level) -> void {
    const int s = 1 << level;
    if (pu >= PU || pv >= PV) return;
    const bool inGrid = pu >= kFarEdgeMargin && pv >= kFarEdgeMargin &&
                        pu + s <= PU - kFarEdgeMargin && pv + s <= PV - kFarEdgeMargin;
    auto quarters = [&] {
      if (level <= kFarMinLevel) return;
      const int h = s / 2;
      for (int dv = 0; dv < 2; ++dv)
        for (int du = 0; du < 2; ++du) self(self, got, pu + du * h, pv + dv * h, level - 1);
    };
    if (!inGrid) return quarters();
    // The block's control nodes: its heights' range and second differences.
    const int i0 = pu, i1 = pu + s + 2, j0 = pv, j1 = pv + s + 2;
    double zLo = std::numeric_limits<double>::infinity(), zHi = -zLo, duu = 0, dvv = 0, duv = 0;
    for (int j = j0; j <= j1; ++j) {
      const double* row = &net.z[static_cast<size_t>(j) * nx];
      const double* next = j < j1 ? row + nx : nullptr;
      const double* prev = j > j0 ? row - nx : nullptr;
      for (int i = i0; i <= i1; ++i) {
        zLo = std::min(zLo, row[i]);
        zHi = std::max(zHi, row[i]);
        if (i > i0 && i < i1) duu = std::max(duu, std::abs(row[i - 1] - 2 * row[i] + row[i + 1]));
        if (prev && next) dvv = std::max(dvv, std::abs(prev[i] - 2 * row[i] + next[i]));
        if (next && i < i1)
          duv = std::max(duv, std::abs(next[i + 1] - next[i] - row[i + 1] + row[i]));
      }
    }
    const std::array<glm::dvec3, 8> corners = ControlBox(net, i0, i1, j0, j1, zLo, zHi);
    const FrustumSide side = SideOf(corners, planes);
    if (side == FrustumSide::Outside) return;  // the patches' own tests cull each
    if (side == FrustumSide::Across) return quarters();
    double nearest = std::numeric_limits<double>::infinity();
    terrain::Box2 halfBox;
    for (const glm::dvec3& c : corners) {
      nearest = std::min(nearest, camera.Depth(c));
      halfBox.Extend(halfCam.Project(c).px);
    }
    PatchMeasure m;
    m.culled = false;
    std::array<terrain::SurfacePoint, 9> points;
    for (int b = 0; b < 3; ++b)
      for (int a = 0; a < 3; ++a)
        points[b * 3 + a] = surface.Evaluate(pu + 0.5 * s * a, pv + 0.5 * s * b);
    std::array<glm::dvec3, 9> samples;
    MeasureSamples(points, camera, m, samples);
    bool capped = false;
    glm::dvec2 counts;
    PatchPlan plan = PlanFromMeasure(m, budget, &capped, &counts);
    if (capped || plan.nu > s || plan.nv > s) return quarters();
    plan.nu = std::min(PowerOfTwoNearest(counts.x), s);
    plan.nv = std::min(PowerOfTwoNearest(counts.y), s);
    // The samples may miss detail between them; the control net may not.
    const double limitM = budget.maxErrorPx / (2.0 * lift * camera.PxPerMetre(nearest));
    while (!CellsWithin(net, pu, pv, s, plan, jitter, limitM)) {
      if (plan.nu == s && plan.nv == s) return quarters();
      plan.nu = std::min(2 * plan.nu, s);
      plan.nv = std::min(2 * plan.nv, s);
    }
    if (capped || plan.nu * plan.nv * kFarPatchesPerCell > s * s) return quarters();
    got.far.push_back({pu, pv, s, plan, halfBox, nearest});
    for (int dv = 0; dv < s; ++dv)
      std::fill_n(out.inFar.begin() + static_cast<ptrdiff_t>(pv + dv) * PU + pu, s, 1);
    if (occluder)
      AddOccluderFacets(samples,
                        kOccluderSafety * s * s * 0.25 * 0.25 / 2.0 * (duu + 2 * duv + dvv),
                        got.occluder);
  };
  const int top = 1 << kMaxBlockLevel, topsU = (PU + top - 1) / top, topsV = (PV + top - 1) / top;
  const size_t tops = static_cast<size_t>(topsU) * topsV;
  std::vector<Gathered> gathered(static_cast<size_t>(threads));
  // Chunks write disjoint patches of inFar; their blocks are merged in order.
  ForEachChunk(tops, threads, [&](size_t chunk, size_t begin, size_t end) {
    for (size_t t = begin; t < end; ++t)
      tryBlock(tryBlock, gathered[chunk], static_cast<int>(t % topsU) * top,
               static_cast<int>(t / topsU) * top, kMaxBlockLevel);
  });
  for (Gathered& got : gathered) {
    out.far.insert(out.far.end(), got.far.begin(), got.far.end());
    if (occluder) RasterizeDepthInto(*occluder, got.occluder, halfCam);
  }
}
PatchPlans MeasureAndPlan(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                          const TessellationParams& params, bool farBlocks,
                          TessellationStats& stats) {
  const int PU = surface.patchesU(), PV = surface.patchesV();
  stats.patches = PU * PV;
  PatchPlans out;
  Budget& budget = out.budget;
  budget.cellAreaPx = 2.0 / params.facetsPerPixel;
  budget.maxEdgePx =
      params.maxEdgePx > 0 ? params.maxEdgePx : 3.0 / std::sqrt(params.facetsPerPixel);
  budget.maxErrorPx = params.maxErrorPx;
  budget.maxSubdivisions = params.maxSubdivisions;
  budget.jitterGrowth = 1.0 + 2.0 * params.jitter;

  const std::array<terrain::Plane, 5> planes = camera.FrustumPlanes();
  const int threads = params.threads > 0 ? params.threads : StageThreads();
  const size_t patches = static_cast<size_t>(PU) * PV;
  SparseMeasures& measures = out.measures;
  measures.Reset(patches);
  // The occluder is rasterized at half resolution (the same frustum, one
  // sample per 2 x 2 pixels), in parts of kOccluderPart facets, so it never
  // holds more than a part in memory.
  const terrain::Camera halfCam = HalfCamera(camera);
  const terrain::ViewParams& half = halfCam.params();
  DepthRaster occluderDepth;
  const bool occ = params.occlusionCulling;
  if (occ) {
    occluderDepth.width = half.widthPx;
    occluderDepth.height = half.heightPx;
    occluderDepth.invDepth.assign(static_cast<size_t>(half.widthPx) * half.heightPx, 0.0f);
  }
  if (farBlocks) {
    out.inFar.assign(patches, 0);
    PlanFarBlocks(surface, camera, planes, halfCam, budget, threads, occ ? &occluderDepth : nullptr,
                  out);
  }
  auto inFar = [&](size_t k) { return !out.inFar.empty() && out.inFar[k]; };
  std::vector<std::array<terrain::SpanBasis, 3>> basesU(PU), basesV(PV);
  for (int pu = 0; pu < PU; ++pu)
    for (int a = 0; a < 3; ++a)
      basesU[pu][a] = terrain::CubicBasis(surface.net().nx(), pu + 0.5 * a);
  for (int pv = 0; pv < PV; ++pv)
    for (int b = 0; b < 3; ++b)
      basesV[pv][b] = terrain::CubicBasis(surface.net().ny(), pv + 0.5 * b);
  // Blocks of kCullBlock x kCullBlock patches whose control nodes' bounding
  // box lies wholly outside one frustum plane are culled without a patch
  // measured: every patch's hull lies in that box, so MeasurePatch would cull
  // each by the same plane (the 1 mm margin covers rounding).
  const terrain::ControlNet& net = surface.net();
  const int blocksU = (PU + kCullBlock - 1) / kCullBlock;
  const size_t blocksV = static_cast<size_t>((PV + kCullBlock - 1) / kCullBlock);
  auto boxOutside = [&](int i0, int i1, int j0, int j1) {
    double zLo = net.z[static_cast<size_t>(j0) * net.nx() + i0], zHi = zLo;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double z = net.z[static_cast<size_t>(j) * net.nx() + i];
        zLo = std::min(zLo, z);
        zHi = std::max(zHi, z);
      }
    return SideOf(ControlBox(net, i0, i1, j0, j1, zLo, zHi), planes) == FrustumSide::Outside;
  };
  // Bands of kCullBlock rows in chunks, each with its own measures and its
  // own occluder raster; the measures are merged in order and the rasters
  // sample by sample (the nearer), so any thread count gives the same.
  struct Band {
    std::vector<PatchMeasure> list;
    std::vector<uint32_t> patch;
    int measured = 0;
    DepthRaster depth;
    SurfaceMesh occluder;
  };
  std::vector<Band> bands(static_cast<size_t>(threads));
  ForEachChunk(blocksV, threads, [&](size_t chunk, size_t begin, size_t end) {
    Band& band = bands[chunk];
    SurfaceMesh* bandOcc = occ ? &band.occluder : nullptr;
    if (occ) {
      band.depth.width = occluderDepth.width;
      band.depth.height = occluderDepth.height;
      band.depth.invDepth.assign(occluderDepth.invDepth.size(), 0.0f);
    }
    std::vector<uint8_t> blockCulled(blocksU);
    const int pv1 = std::min(PV, static_cast<int>(end) * kCullBlock);
    for (int pv = static_cast<int>(begin) * kCullBlock; pv < pv1; ++pv) {
      if (pv % kCullBlock == 0)
        for (int bu = 0; bu < blocksU; ++bu) {
          const int pu0 = bu * kCullBlock;
          blockCulled[bu] = boxOutside(pu0, std::min(pu0 + kCullBlock - 1, PU - 1) + 3, pv,
                                       std::min(pv + kCullBlock - 1, PV - 1) + 3);
        }
      for (int pu = 0; pu < PU; ++pu) {
        const size_t k = static_cast<size_t>(pv) * PU + pu;
        if (blockCulled[pu / kCullBlock] || inFar(k)) continue;
        const PatchMeasure m =
            MeasurePatch(surface, camera, planes, pu, pv, basesU[pu], basesV[pv], bandOcc);
        ++band.measured;
        if (m.culled) continue;
        band.list.push_back(m);
        band.patch.push_back(static_cast<uint32_t>(k));
      }
      if (occ && (pv + 1 == pv1 || band.occluder.triangles.size() >= kOccluderPart)) {
        RasterizeDepthInto(band.depth, band.occluder, halfCam);
        band.occluder.positions.clear();
        band.occluder.triangles.clear();
      }
    }
  });
  for (Band& band : bands) {
    for (size_t e = 0; e < band.list.size(); ++e) measures.Add(band.patch[e], band.list[e]);
    stats.patchesMeasured += band.measured;
    if (occ && !band.depth.invDepth.empty())
      for (size_t i = 0; i < occluderDepth.invDepth.size(); ++i)
        occluderDepth.invDepth[i] = std::max(occluderDepth.invDepth[i], band.depth.invDepth[i]);
  }
  if (occ) {
    const OccluderBlocks blocks = BlocksOf(occluderDepth, kOccluderBlock / 2);
    stats.patchesOccluded = MarkOccluded(measures, PU, surface, camera, halfCam, blocks);
    // A far block whose control box the occluder hides needs one quad, as a hidden patch does.
    for (FarBlock& fb : out.far)
      if (blocks.Hides(fb.halfBox, fb.nearest, false)) {
        fb.plan = {1, 1};
        stats.patchesOccluded += fb.size * fb.size;
      }
    // Facets are tested sample by sample (one sample all round for safety),
    // which lets small facets near an occluder's edge go too.
    out.occluder = BlocksOf(occluderDepth, 1);
  }
  BigVector<PatchPlan>& plans = out.plans;
  plans.assign(patches, {});
  for (size_t e = 0; e < measures.list.size(); ++e) {
    bool capped = false;
    plans[measures.patch[e]] = PlanFromMeasure(measures.list[e], budget, &capped);
    if (capped) ++stats.patchesCapped;
  }
  size_t far = 0;
  for (const FarBlock& fb : out.far) far += static_cast<size_t>(fb.size) * fb.size;
  stats.patchesCulled = static_cast<int>(patches - measures.list.size() - far);
  return out;
}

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

}  // namespace

TessellationPlan PlanTessellation(const terrain::BSplineSurface& surface,
                                  const terrain::Camera& camera, const TessellationParams& params,
                                  TessellationStats* statsOut) {
  TessellationStats stats;
  PatchPlans pp = MeasureAndPlan(surface, camera, params, false, stats);
  const int PU = surface.patchesU(), PV = surface.patchesV();
  TessellationPlan out;
  out.patchesU = PU;
  out.patchesV = PV;
  out.patches.assign(pp.plans.begin(), pp.plans.end());
  ApplyFacetBudget(
      out.patches, [](PatchPlan& p) -> PatchPlan& { return p; }, params, camera, stats);
  auto planAt = [&](int pu, int pv) -> PatchPlan {
    if (pu < 0 || pv < 0 || pu >= PU || pv >= PV) return {};
    return out.patches[static_cast<size_t>(pv) * PU + pu];
  };
  // Shared edges take the finer neighbour's count, so both sides agree. The
  // GPU plan keeps every patch its own (no merged blocks).
  out.uEdgeCount.assign(static_cast<size_t>(PU) * (PV + 1), 0);
  out.vEdgeCount.assign(static_cast<size_t>(PU + 1) * PV, 0);
  for (int b = 0; b <= PV; ++b)
    for (int a = 0; a < PU; ++a)
      out.uEdgeCount[out.UEdge(a, b)] = std::max(planAt(a, b - 1).nu, planAt(a, b).nu);
  for (int b = 0; b < PV; ++b)
    for (int a = 0; a <= PU; ++a)
      out.vEdgeCount[out.VEdge(a, b)] = std::max(planAt(a - 1, b).nv, planAt(a, b).nv);
  if (statsOut) *statsOut = stats;
  return out;
}

SurfaceMesh Tessellate(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                       const TessellationParams& params, TessellationStats* statsOut) {
  Timer timer;
  TessellationStats stats;
  SurfaceMesh mesh;
  mesh.originXY = camera.originXY();
  const int PU = surface.patchesU(), PV = surface.patchesV();

  // 1. Measure each patch, mark what nearer terrain hides, then plan.
  PatchPlans pp = MeasureAndPlan(surface, camera, params,
                                 params.farBlocks && params.topology == Topology::Grid, stats);
  const std::array<terrain::Plane, 5> planes = camera.FrustumPlanes();
  const Budget& budget = pp.budget;
  SparseMeasures& measures = pp.measures;
  BigVector<PatchPlan>& plans = pp.plans;

  // 2. Blocks: aligned squares of 2^k patches that each need only one quad
  // and that one quad would still serve (far field, patches under a pixel,
  // hidden terrain) become one block; every other live patch is its own.
  // How a block without interior points connects its sides (step 5).
  enum class Ring : uint8_t { Grid, Fan, ZipSouthNorth, ZipWestEast };
  struct Block {
    int pu = 0, pv = 0, size = 1;
    PatchPlan plan;
    Ring ring = Ring::Grid;
    uint8_t apex = 0;  // Fan: the corner fanned from, 0 south-west, then counter-clockwise
  };
  std::vector<Block> blocks;
  BigVector<int> owner(plans.size(), -1);
  BigVector<uint8_t> corner(static_cast<size_t>(PU + 1) * (PV + 1), 0);
  {
    // Per level: whether each aligned block merges, and its measure.
    std::vector<BigVector<uint8_t>> ok(1);
    // A block that needs two cells, split at its middle across u (1) or v (2),
    // whose four children would each need one: it replaces their four quads.
    std::vector<BigVector<uint8_t>> split(1);
    // Measures only for blocks whose four children merged, level 0 the patches'.
    std::vector<SparseMeasures> levelMeasure(1);
    ok[0].resize(plans.size());
    for (size_t k = 0; k < plans.size(); ++k) ok[0][k] = plans[k].nu == 1 && plans[k].nv == 1;
    levelMeasure[0] = std::move(measures);
    const int maxLevel = params.topology == Topology::Grid ? kMaxBlockLevel : 0;
    for (int level = 1; level <= maxLevel; ++level) {
      const int s = 1 << level, cw = PU >> (level - 1), bw = PU >> level, bh = PV >> level;
      if (bw == 0 || bh == 0) break;
      ok.emplace_back(static_cast<size_t>(bw) * bh, 0);
      split.emplace_back(static_cast<size_t>(bw) * bh, 0);
      levelMeasure.emplace_back();
      levelMeasure.back().Reset(static_cast<size_t>(bw) * bh);
      bool any = false;
      for (int j = 0; j < bh; ++j)
        for (int i = 0; i < bw; ++i) {
          bool all = true, coarse = true, folds = false;
          for (int dj = 0; dj < 2; ++dj)
            for (int di = 0; di < 2; ++di)
              all = all && ok[level - 1][static_cast<size_t>(2 * j + dj) * cw + (2 * i + di)];
          if (!all) continue;
          double muu = 0, mvv = 0, muv = 0;
          for (int dj = 0; dj < 2; ++dj)
            for (int di = 0; di < 2; ++di) {
              size_t c = static_cast<size_t>(2 * j + dj) * cw + (2 * i + di);
              const PatchMeasure& cm = levelMeasure[level - 1].At(c);
              coarse = coarse && (cm.coarse || cm.hidden);
              folds = folds || cm.folds;
              muu = std::max(muu, cm.muu);
              mvv = std::max(mvv, cm.mvv);
              muv = std::max(muv, cm.muv);
            }
          glm::dvec2 sc[3][3];
          for (int b = 0; b < 3; ++b)
            for (int a = 0; a < 3; ++a)
              sc[a][b] = ProjectClamped(
                  camera, surface.Evaluate(i * s + 0.5 * s * a, j * s + 0.5 * s * b).p);
          PatchMeasure bm;
          bm.culled = false;
          bm.coarse = coarse;
          bm.folds = folds;
          ScreenMetrics(sc, bm);
          // Curvature per block parameter: at least the children's, twice as long a step.
          bm.muu = std::max(bm.muu, 4.0 * muu);
          bm.mvv = std::max(bm.mvv, 4.0 * mvv);
          bm.muv = std::max(bm.muv, 4.0 * muv);
          bool capped = false;
          PatchPlan bp = PlanFromMeasure(bm, budget, &capped);
          levelMeasure[level].Add(static_cast<size_t>(j) * bw + i, bm);
          if (bp.nu == 1 && bp.nv == 1) {
            ok[level][static_cast<size_t>(j) * bw + i] = 1;
            any = true;
          } else if (bp.nu + bp.nv == 3) {
            split[level][static_cast<size_t>(j) * bw + i] = bp.nu == 2 ? 1 : 2;
          }
        }
      if (!any) break;
    }
    auto addBlock = [&](int pu, int pv, int size, PatchPlan plan) {
      int id = static_cast<int>(blocks.size());
      blocks.push_back({pu, pv, size, plan});
      for (int dv = 0; dv < size; ++dv)
        for (int du = 0; du < size; ++du) owner[static_cast<size_t>(pv + dv) * PU + pu + du] = id;
      for (int b : {pv, pv + size})
        for (int a : {pu, pu + size}) corner[static_cast<size_t>(b) * (PU + 1) + a] = 1;
    };
    // Far blocks first: their cells are whole patches, so the nodes between
    // them on the block's sides are where its rows and columns meet them.
    for (const FarBlock& fb : pp.far) {
      addBlock(fb.pu, fb.pv, fb.size, fb.plan);
      stats.patchesMerged += fb.size * fb.size;
      stats.patchesFar += fb.size * fb.size;
      for (int k = 1; k < fb.plan.nu; ++k)
        for (int b : {fb.pv, fb.pv + fb.size})
          corner[static_cast<size_t>(b) * (PU + 1) + fb.pu + k * fb.size / fb.plan.nu] = 1;
      for (int l = 1; l < fb.plan.nv; ++l)
        for (int a : {fb.pu, fb.pu + fb.size})
          corner[static_cast<size_t>(fb.pv + l * fb.size / fb.plan.nv) * (PU + 1) + a] = 1;
    }
    for (int level = static_cast<int>(ok.size()) - 1; level >= 1; --level) {
      const int s = 1 << level, bw = PU >> level, bh = PV >> level;
      for (int j = 0; j < bh; ++j)
        for (int i = 0; i < bw; ++i)
          if (ok[level][static_cast<size_t>(j) * bw + i] &&
              owner[static_cast<size_t>(j * s) * PU + i * s] < 0) {
            addBlock(i * s, j * s, s, {1, 1});
            stats.patchesMerged += s * s;
          }
      for (int j = 0; j < bh; ++j)
        for (int i = 0; i < bw; ++i)
          if (const uint8_t across = split[level][static_cast<size_t>(j) * bw + i];
              across && owner[static_cast<size_t>(j * s) * PU + i * s] < 0) {
            addBlock(i * s, j * s, s, {across == 1 ? 2 : 1, across == 1 ? 1 : 2});
            // The middle nodes of the two sides it splits between.
            const int h = s / 2;
            for (auto [a, b] :
                 across == 1
                     ? std::array{std::pair{i * s + h, j * s}, std::pair{i * s + h, j * s + s}}
                     : std::array{std::pair{i * s, j * s + h}, std::pair{i * s + s, j * s + h}})
              corner[static_cast<size_t>(b) * (PU + 1) + a] = 1;
            stats.patchesMerged += s * s;
          }
    }
    for (int pv = 0; pv < PV; ++pv)
      for (int pu = 0; pu < PU; ++pu) {
        size_t pi = static_cast<size_t>(pv) * PU + pu;
        if (plans[pi].nu > 0 && owner[pi] < 0) addBlock(pu, pv, 1, plans[pi]);
      }
  }
  measures = {};
  // What a block asks of a unit patch edge on its side: a patch its own
  // count, a merged block none between the nodes it needs.
  auto uDemand = [&](int pu, int pv) -> int {
    if (pu < 0 || pv < 0 || pu >= PU || pv >= PV) return 0;
    int id = owner[static_cast<size_t>(pv) * PU + pu];
    if (id < 0) return 0;
    return blocks[id].size == 1 ? blocks[id].plan.nu : 1;
  };
  auto vDemand = [&](int pu, int pv) -> int {
    if (pu < 0 || pv < 0 || pu >= PU || pv >= PV) return 0;
    int id = owner[static_cast<size_t>(pv) * PU + pu];
    if (id < 0) return 0;
    return blocks[id].size == 1 ? blocks[id].plan.nv : 1;
  };

  // 3. Shared edges take the finer neighbour's count, so both sides agree.
  // u-edge (a, b) runs from node (a, b) to (a + 1, b); v-edge (a, b) from (a, b) to (a, b + 1).
  auto uEdgeIndex = [&](int a, int b) { return static_cast<size_t>(b) * PU + a; };
  auto vEdgeIndex = [&](int a, int b) { return static_cast<size_t>(b) * (PU + 1) + a; };
  BigVector<int> uEdgeCount(static_cast<size_t>(PU) * (PV + 1), 0);
  BigVector<int> vEdgeCount(static_cast<size_t>(PU + 1) * PV, 0);
  for (int b = 0; b <= PV; ++b)
    for (int a = 0; a < PU; ++a)
      uEdgeCount[uEdgeIndex(a, b)] = std::max(uDemand(a, b - 1), uDemand(a, b));
  for (int b = 0; b < PV; ++b)
    for (int a = 0; a <= PU; ++a)
      vEdgeCount[vEdgeIndex(a, b)] = std::max(vDemand(a - 1, b), vDemand(a, b));
  auto cornerAt = [&](int a, int b) { return corner[static_cast<size_t>(b) * (PU + 1) + a] != 0; };

  ApplyFacetBudget(
      blocks, [](Block& bk) -> PatchPlan& { return bk.plan; }, params, camera, stats);
  // Edge counts follow the (possibly coarsened) plans of single patches.
  for (int b = 0; b <= PV; ++b)
    for (int a = 0; a < PU; ++a)
      uEdgeCount[uEdgeIndex(a, b)] = std::max(uDemand(a, b - 1), uDemand(a, b));
  for (int b = 0; b < PV; ++b)
    for (int a = 0; a <= PU; ++a)
      vEdgeCount[vEdgeIndex(a, b)] = std::max(vDemand(a - 1, b), vDemand(a, b));

  // A block with any side holding more than its two corners needs interior points to zip against.
  auto sidePoints = [&](const Block& bk, int axis, int fixed) {
    int n = 1;
    for (int k = 0; k < bk.size; ++k) {
      int a = axis == 0 ? bk.pu + k : fixed, b = axis == 0 ? fixed : bk.pv + k;
      n += (axis == 0 ? uEdgeCount[uEdgeIndex(a, b)] : vEdgeCount[vEdgeIndex(a, b)]) - 1;
      n += k + 1 < bk.size && cornerAt(axis == 0 ? a + 1 : a, axis == 0 ? b : b + 1) ? 1 : 0;
    }
    return n + 1;
  };
  // A block one cell thick, or one quad, whose finer neighbours put points on
  // its sides needs none inside: its ground outline is a rectangle, so a
  // strip zipped between two opposite sides, or a fan from a corner whose two
  // sides hold only their ends, tiles it (the error bound held for the one
  // cell, and the extra points lie on the surface).
  const bool rings = params.topology == Topology::Grid;
  for (Block& bk : blocks) {
    const bool s = sidePoints(bk, 0, bk.pv) > 2, n = sidePoints(bk, 0, bk.pv + bk.size) > 2;
    const bool w = sidePoints(bk, 1, bk.pu) > 2, e = sidePoints(bk, 1, bk.pu + bk.size) > 2;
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

  // 4. Sample the surface: nodes and edge points once each, then block interiors.
  size_t estimate = 0;
  for (const Block& bk : blocks) estimate += static_cast<size_t>(bk.plan.nu + 1) * (bk.plan.nv + 1);
  if (estimate > kMaxVertices)
    ThrowUsage("the tessellation would need " + std::to_string(estimate) + " vertices, more than " +
               std::to_string(kMaxVertices) +
               "; lower tessellation.facets_per_pixel or max_subdivisions, or the image size");
  // Vertices on shared edges are counted twice above; a block has about nu nv
  // vertices of its own and twice that many facets.
  size_t own = 0;
  for (const Block& bk : blocks) own += static_cast<size_t>(bk.plan.nu) * bk.plan.nv;
  mesh.positions.reserve(own + own / 16);
  mesh.normals.reserve(own + own / 16);
  mesh.uvs.reserve(own + own / 16);
  mesh.triangles.reserve(2 * own + own / 8);
  const double jitter = params.jitter;
  MeshBuilder builder(mesh);
  BigVector<uint32_t> nodeId(static_cast<size_t>(PU + 1) * (PV + 1), kNone);
  BigVector<uint32_t> uEdgeFirst(uEdgeCount.size(), kNone), vEdgeFirst(vEdgeCount.size(), kNone);
  auto node = [&](int a, int b) {
    uint32_t& id = nodeId[static_cast<size_t>(b) * (PU + 1) + a];
    if (id == kNone) id = builder.Add(surface.Evaluate(a, b), a, b);
    return id;
  };
  // The interior points of a unit patch edge, created once and shared by both
  // sides: from node (a, b) along u (axis 0) or v (axis 1), `count` steps,
  // each point sliding along the edge by up to `jitter` of a step.
  auto edgePoints = [&](int axis, int a, int b) {
    const size_t e = axis == 0 ? uEdgeIndex(a, b) : vEdgeIndex(a, b);
    uint32_t& first = (axis == 0 ? uEdgeFirst : vEdgeFirst)[e];
    if (first == kNone) {
      const int n = (axis == 0 ? uEdgeCount : vEdgeCount)[e];
      first = static_cast<uint32_t>(mesh.positions.size());
      for (int k = 1; k < n; ++k) {
        double j = jitter > 0
                       ? jitter * JitterOf(JitterKey(axis + 1, e, static_cast<uint64_t>(k), 0)).x
                       : 0.0;
        double t = (k + j) / n;
        double u = axis == 0 ? a + t : a, v = axis == 0 ? b : b + t;
        builder.Add(surface.Evaluate(u, v), u, v);
      }
    }
    return first;
  };
  // A block side from its low corner to its high one: the corners, the nodes
  // between them that other blocks need, and every unit edge's points.
  // Appended to `sides`; returns where it starts.
  BigVector<uint32_t> sides;
  sides.reserve(4 * blocks.size() + blocks.size() / 2);
  auto side = [&](const Block& bk, int axis, int fixed) {
    const uint32_t start = static_cast<uint32_t>(sides.size());
    auto& out = sides;
    out.push_back(axis == 0 ? node(bk.pu, fixed) : node(fixed, bk.pv));
    for (int k = 0; k < bk.size; ++k) {
      int a = axis == 0 ? bk.pu + k : fixed, b = axis == 0 ? fixed : bk.pv + k;
      int count = axis == 0 ? uEdgeCount[uEdgeIndex(a, b)] : vEdgeCount[vEdgeIndex(a, b)];
      if (count > 1) {
        uint32_t first = edgePoints(axis, a, b);
        for (int q = 1; q < count; ++q) out.push_back(first + static_cast<uint32_t>(q - 1));
      }
      int na = axis == 0 ? a + 1 : a, nb = axis == 0 ? b : b + 1;
      if (k + 1 == bk.size || cornerAt(na, nb)) out.push_back(node(na, nb));
    }
    return start;
  };

  // A block's sides, each from its start in `sides` to the next side's.
  struct PatchVertices {
    uint32_t side[5] = {};  // south, north, west, east, end
    uint32_t interiorFirst = 0;
  };
  auto sideOf = [&](const PatchVertices& pvx, int k) {
    return std::span<const uint32_t>(sides.data() + pvx.side[k], pvx.side[k + 1] - pvx.side[k]);
  };
  std::vector<PatchVertices> patchVerts(blocks.size());
  std::vector<double> us, vs;
  std::vector<terrain::SurfacePoint> grid;
  for (size_t bi = 0; bi < blocks.size(); ++bi) {
    const Block& bk = blocks[bi];
    const PatchPlan& plan = bk.plan;
    const int pu = bk.pu, pv = bk.pv;
    const double sz = bk.size;
    const size_t pi = static_cast<size_t>(pv) * PU + pu;
    PatchVertices& pvx = patchVerts[bi];
    pvx.side[0] = side(bk, 0, pv);
    pvx.side[1] = side(bk, 0, pv + bk.size);
    pvx.side[2] = side(bk, 1, pu);
    pvx.side[3] = side(bk, 1, pu + bk.size);
    pvx.side[4] = static_cast<uint32_t>(sides.size());
    pvx.interiorFirst = static_cast<uint32_t>(mesh.positions.size());
    if (plan.nu >= 2 && plan.nv >= 2) {
      if (jitter > 0) {
        // Jittered interior samples, each evaluated on its own. The offset is
        // isotropic on the ground, a share of the shorter step, so rows of
        // long thin cells do not tilt far enough to fold their zips.
        const double step = jitter * sz * std::min(1.0 / plan.nu, 1.0 / plan.nv);
        for (int l = 1; l < plan.nv; ++l)
          for (int k = 1; k < plan.nu; ++k) {
            // The four inner corners stay put: each is shared by two strips
            // whose facets must stay on their own sides of it.
            const bool innerCorner = (k == 1 || k == plan.nu - 1) && (l == 1 || l == plan.nv - 1);
            glm::dvec2 j = innerCorner ? glm::dvec2(0.0)
                                       : step * JitterOf(JitterKey(3, pi, static_cast<uint64_t>(k),
                                                                   static_cast<uint64_t>(l)));
            double u = pu + sz * k / plan.nu + j.x;
            double v = pv + sz * l / plan.nv + j.y;
            builder.Add(surface.Evaluate(u, v), u, v);
          }
      } else {
        us.resize(plan.nu - 1);
        vs.resize(plan.nv - 1);
        for (int k = 1; k < plan.nu; ++k) us[k - 1] = pu + sz * k / plan.nu;
        for (int l = 1; l < plan.nv; ++l) vs[l - 1] = pv + sz * l / plan.nv;
        grid.resize(us.size() * vs.size());
        surface.EvaluateGrid(us, vs, grid);
        for (size_t l = 0; l < vs.size(); ++l)
          for (size_t k = 0; k < us.size(); ++k) builder.Add(grid[l * us.size() + k], us[k], vs[l]);
      }
    }
  }
  stats.verticesSampled = mesh.positions.size();
  stats.tessellationSeconds = timer.Lap();

  // 5. Connect, dropping (block by block, so they never pile up) facets
  // wholly outside one frustum plane and facets the occluder hides (it lies
  // under the surface, so the surface hides them too: the depth mask is the
  // same without them).
  const terrain::Camera halfCam = HalfCamera(camera);
  auto outcode = [&](uint32_t v) {
    uint8_t code = 0;
    for (int k = 0; k < 5; ++k)
      if (planes[k].Distance(mesh.positions[v]) < 0.0) code |= static_cast<uint8_t>(1u << k);
    return code;
  };
  auto hidden = [&](const std::array<uint32_t, 3>& t) {
    if (!params.dropHiddenFacets || pp.occluder.farthest.empty()) return false;
    terrain::Box2 box;
    double nearest = std::numeric_limits<double>::infinity();
    for (uint32_t v : t) {
      terrain::ScreenPoint sp = halfCam.Project(mesh.positions[v]);
      if (!(sp.depth > camera.nearM())) return false;
      nearest = std::min(nearest, sp.depth);
      box.Extend(sp.px);
    }
    return pp.occluder.Hides(box, nearest, true);
  };
  auto cullFrom = [&](size_t first) {
    size_t kept = first;
    for (size_t f = first; f < mesh.triangles.size(); ++f) {
      const std::array<uint32_t, 3> t = mesh.triangles[f];
      if (outcode(t[0]) & outcode(t[1]) & outcode(t[2])) {
        ++stats.facetsCulled;
      } else if (hidden(t)) {
        ++stats.facetsHidden;
      } else {
        mesh.triangles[kept++] = t;
      }
    }
    mesh.triangles.resize(kept);
  };
  if (params.topology == Topology::Grid) {
    std::vector<uint32_t> row, ringPts;
    size_t settled = 0;  // facets before this one have been through cullFrom
    for (size_t bi = 0; bi < blocks.size(); ++bi) {
      cullFrom(settled);
      settled = mesh.triangles.size();
      const Block& bk = blocks[bi];
      const PatchPlan& plan = bk.plan;
      const int pu = bk.pu, pv = bk.pv;
      const double sz = bk.size;
      const PatchVertices& pvx = patchVerts[bi];
      const std::span<const uint32_t> south = sideOf(pvx, 0), north = sideOf(pvx, 1),
                                      west = sideOf(pvx, 2), east = sideOf(pvx, 3);
      const int parity = pu + pv;
      if (bk.ring == Ring::ZipSouthNorth) {
        builder.Zip(south, north, 0, parity);
        continue;
      }
      if (bk.ring == Ring::ZipWestEast) {
        builder.Zip(west, east, 1, parity);
        continue;
      }
      if (bk.ring == Ring::Fan) {
        // The outline counter-clockwise from the south-west corner, then a fan from the apex.
        ringPts.assign(south.begin(), south.end() - 1);
        ringPts.insert(ringPts.end(), east.begin(), east.end() - 1);
        ringPts.insert(ringPts.end(), north.rbegin(), north.rend() - 1);
        ringPts.insert(ringPts.end(), west.rbegin(), west.rend() - 1);
        const uint32_t ends[4] = {south.front(), south.back(), north.back(), north.front()};
        const size_t k = ringPts.size();
        const size_t a = static_cast<size_t>(
            std::find(ringPts.begin(), ringPts.end(), ends[bk.apex]) - ringPts.begin());
        for (size_t i = 1; i + 1 < k; ++i)
          builder.Tri(ringPts[a], ringPts[(a + i) % k], ringPts[(a + i + 1) % k]);
        continue;
      }
      if (plan.nu == 1 && plan.nv == 1) {
        builder.Quad(south[0], south[1], north[1], north[0], parity);
        continue;
      }
      const int nu = plan.nu, nv = plan.nv;
      auto inner = [&](int k, int l) {
        return pvx.interiorFirst + static_cast<uint32_t>((l - 1) * (nu - 1) + (k - 1));
      };
      auto connect = [&] {
        for (int l = 1; l + 1 < nv; ++l)
          for (int k = 1; k + 1 < nu; ++k)
            builder.Quad(inner(k, l), inner(k + 1, l), inner(k + 1, l + 1), inner(k, l + 1),
                         parity + k + l);
        row.clear();
        for (int k = 1; k < nu; ++k) row.push_back(inner(k, 1));
        builder.Zip(south, row, 0, parity);
        row.clear();
        for (int k = 1; k < nu; ++k) row.push_back(inner(k, nv - 1));
        builder.Zip(north, row, 0, parity + nv);
        row.clear();
        for (int l = 1; l < nv; ++l) row.push_back(inner(1, l));
        builder.Zip(west, row, 1, parity);
        row.clear();
        for (int l = 1; l < nv; ++l) row.push_back(inner(nu - 1, l));
        builder.Zip(east, row, 1, parity + nu);
      };
      const size_t firstFacet = mesh.triangles.size();
      connect();
      // Jitter can, rarely, fold a facet over its neighbour in a long thin
      // strip. The block's facets must tile its outline exactly once; when
      // they do not, its interior goes back to the regular grid, which
      // always tiles (its edges keep their jitter, which only slides along them).
      if (jitter > 0 && !builder.TilesOutline(firstFacet, south, east, north, west)) {
        mesh.triangles.resize(firstFacet);
        for (int l = 1; l < nv; ++l)
          for (int k = 1; k < nu; ++k) {
            double u = pu + sz * k / nu, v = pv + sz * l / nv;
            builder.Set(inner(k, l), surface.Evaluate(u, v), u, v);
          }
        connect();
        ++stats.patchesUnjittered;
      }
    }
    cullFrom(settled);
  } else {
    BigVector<std::array<uint32_t, 3>> tris = DelaunayTriangulateXY(mesh.positions);
    // Delaunay also bridges the gaps left by culled patches; drop facets wider than a patch.
    for (const auto& t : tris) {
      glm::dvec2 lo = glm::min(mesh.uvs[t[0]], glm::min(mesh.uvs[t[1]], mesh.uvs[t[2]]));
      glm::dvec2 hi = glm::max(mesh.uvs[t[0]], glm::max(mesh.uvs[t[1]], mesh.uvs[t[2]]));
      if (hi.x - lo.x <= 1.0 && hi.y - lo.y <= 1.0) mesh.triangles.push_back(t);
    }
    cullFrom(0);
  }

  // Planning and sampling are done: free their structures before the edges are built.
  auto release = [](auto& v) { std::decay_t<decltype(v)>().swap(v); };
  release(patchVerts);
  release(sides);
  release(blocks);
  release(owner);
  release(corner);
  release(nodeId);
  release(uEdgeFirst);
  release(vEdgeFirst);
  release(uEdgeCount);
  release(vEdgeCount);
  release(plans);

  // Vertices that no kept facet uses go; the occluder's blocks are done with.
  KeepFacets(mesh, [](const auto&) { return true; });
  // Sampling reserved for every facet planned; give back what the culls freed.
  mesh.positions.shrink_to_fit();
  mesh.normals.shrink_to_fit();
  mesh.uvs.shrink_to_fit();
  mesh.triangles.shrink_to_fit();
  release(pp.occluder.farthest);
  BuildEdges(mesh);
  stats.topologySeconds = timer.Lap();
  if (statsOut) *statsOut = stats;
  return mesh;
}

}  // namespace penrelief::mesh
