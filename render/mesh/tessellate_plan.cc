#include "render/mesh/tessellate_plan.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "core/parallel.h"
#include "render/mesh/far_blocks.h"

namespace penrelief::mesh {
namespace {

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
  if (!occluder) return m;
  // Second differences of the control heights: how far the surface can dip
  // below facets through the samples.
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
  const SidewaysBend bend = SidewaysBendOf(surface.net(), pu, pu + 3, pv, pv + 3);
  AddOccluderFacets(samples, OccluderDrop(1, duu + bend.uu, duv, dvv + bend.vv), *occluder);
  return m;
}

// The integer nearest x (at least 1) on a log scale: n when x < sqrt(n (n + 1)).
int CountNearest(double x) {
  const double n = std::floor(std::max(x, 1.0));
  return static_cast<int>(x * x < n * (n + 1.0) ? n : n + 1.0);
}

// Marks front-facing patches that nearer terrain hides as coarse (one quad):
// a patch is hidden when the occluder's blocks under its control hull's
// screen box hide it; a large patch partly hidden gets the density of its
// seen share. Returns the number of patches marked.
int MarkOccluded(SparseMeasures& measures, int PU, const terrain::BSplineSurface& surface,
                 const terrain::Camera& cam, const terrain::Camera& halfCam,
                 const OccluderBlocks& ob, int threads) {
  // Each patch on its own, in chunks on the stage's threads.
  std::vector<PerThread<int>> marked(static_cast<size_t>(std::max(threads, 1)));
  ForEachChunk(measures.list.size(), threads, [&](size_t chunk, size_t begin, size_t end) {
    int count = 0;
    for (size_t e = begin; e < end; ++e) {
      PatchMeasure& m = measures.list[e];
      const size_t k = measures.patch[e];
      if (m.culled || m.coarse || m.hidden) continue;
      const int pu = static_cast<int>(k % static_cast<size_t>(PU));
      const int pv = static_cast<int>(k / static_cast<size_t>(PU));
      std::array<glm::dvec3, 16> hull = surface.PatchHull(pu, pv);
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
        ++count;
      } else if (m.area >= kPartialMinAreaPx) {
        m.visibleArea = m.area * VisibleShare(ob, surface, pu, pv, cam.nearM(), halfCam);
      }
    }
    marked[chunk].value = count;
  });
  int total = 0;
  for (const PerThread<int>& m : marked) total += m.value;
  return total;
}

Budget BudgetOf(const TessellationParams& params) {
  Budget budget;
  budget.cellAreaPx = 2.0 / params.facetsPerPixel;
  budget.maxEdgePx =
      params.maxEdgePx > 0 ? params.maxEdgePx : 3.0 / std::sqrt(params.facetsPerPixel);
  budget.maxErrorPx = params.maxErrorPx;
  budget.maxSubdivisions = params.maxSubdivisions;
  budget.jitterGrowth = 1.0 + 2.0 * params.jitter;
  return budget;
}

// An empty inverse-depth raster for `cam`, one sample per pixel.
DepthRaster EmptyRaster(const terrain::Camera& cam) {
  DepthRaster r;
  r.width = cam.params().widthPx;
  r.height = cam.params().heightPx;
  r.invDepth.assign(static_cast<size_t>(r.width) * r.height, 0.0f);
  return r;
}

// Measures every patch not culled in blocks of kCullBlock x kCullBlock and
// not in a far block, drawing their occluder facets into `occluderDepth` when
// given. Blocks whose control nodes' bounding box lies wholly outside one
// frustum plane are culled without a patch measured: every patch's hull lies
// in that box, so MeasurePatch would cull each by the same plane (the 1 mm
// margin covers rounding).
class BandMeasurer {
 public:
  BandMeasurer(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
               const std::array<terrain::Plane, 5>& planes, const terrain::Camera& halfCam,
               const BigVector<uint8_t>& inFar)
      : surface_(surface), camera_(camera), planes_(planes), halfCam_(halfCam), inFar_(inFar) {
    const int PU = surface.patchesU(), PV = surface.patchesV();
    basesU_.resize(PU);
    basesV_.resize(PV);
    for (int pu = 0; pu < PU; ++pu)
      for (int a = 0; a < 3; ++a)
        basesU_[pu][a] = terrain::CubicBasis(surface.net().nx(), pu + 0.5 * a);
    for (int pv = 0; pv < PV; ++pv)
      for (int b = 0; b < 3; ++b)
        basesV_[pv][b] = terrain::CubicBasis(surface.net().ny(), pv + 0.5 * b);
  }

  // Rows of kCullBlock patches are handed out in turn to the threads, each
  // with its own measures and its own occluder raster (near rows cost more
  // than far ones); the measures are merged in patch order and the rasters
  // sample by sample (the nearer), so any thread count gives the same.
  void Measure(int threads, DepthRaster* occluderDepth, SparseMeasures& measures,
               TessellationStats& stats) const {
    const size_t blocksV = static_cast<size_t>((surface_.patchesV() + kCullBlock - 1) / kCullBlock);
    const size_t workers =
        std::clamp<size_t>(static_cast<size_t>(threads), 1, std::max<size_t>(blocksV, 1));
    std::vector<PerThread<Band>> bands(workers);
    std::atomic<size_t> nextRow{0};
    ForEachChunk(workers, static_cast<int>(workers), [&](size_t chunk, size_t, size_t) {
      Band& band = bands[chunk].value;
      if (occluderDepth) {
        band.depth.width = occluderDepth->width;
        band.depth.height = occluderDepth->height;
        band.depth.invDepth.assign(occluderDepth->invDepth.size(), 0.0f);
      }
      for (size_t b; (b = nextRow.fetch_add(1)) < blocksV;)
        MeasureRows(band, static_cast<int>(b) * kCullBlock,
                    std::min(surface_.patchesV(), static_cast<int>(b + 1) * kCullBlock),
                    occluderDepth != nullptr);
    });
    // Each band's patches ascend (its rows were handed out in order): merge them.
    std::vector<size_t> at(bands.size(), 0);
    for (;;) {
      size_t best = bands.size();
      for (size_t k = 0; k < bands.size(); ++k)
        if (at[k] < bands[k].value.patch.size() &&
            (best == bands.size() ||
             bands[k].value.patch[at[k]] < bands[best].value.patch[at[best]]))
          best = k;
      if (best == bands.size()) break;
      measures.Add(bands[best].value.patch[at[best]], bands[best].value.list[at[best]]);
      ++at[best];
    }
    for (PerThread<Band>& b : bands) {
      Band& band = b.value;
      stats.patchesMeasured += band.measured;
      if (occluderDepth && !band.depth.invDepth.empty())
        for (size_t i = 0; i < occluderDepth->invDepth.size(); ++i)
          occluderDepth->invDepth[i] = std::max(occluderDepth->invDepth[i], band.depth.invDepth[i]);
    }
  }

 private:
  struct Band {
    std::vector<PatchMeasure> list;
    std::vector<uint32_t> patch;
    int measured = 0;
    DepthRaster depth;
    SurfaceMesh occluder;
  };

  bool BoxOutside(int i0, int i1, int j0, int j1) const {
    const terrain::ControlNet& net = surface_.net();
    double zLo = net.z[static_cast<size_t>(j0) * net.nx() + i0], zHi = zLo;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double z = net.z[static_cast<size_t>(j) * net.nx() + i];
        zLo = std::min(zLo, z);
        zHi = std::max(zHi, z);
      }
    return SideOf(ControlBox(net, i0, i1, j0, j1, zLo, zHi), planes_) == FrustumSide::Outside;
  }

  // Rows pv0 to pv1 - 1 (pv0 a multiple of kCullBlock) into `band`; the
  // occluder facets are drawn in parts of kOccluderPart facets, so it never
  // holds more than a part in memory.
  void MeasureRows(Band& band, int pv0, int pv1, bool occ) const {
    const int PU = surface_.patchesU(), PV = surface_.patchesV();
    const int blocksU = (PU + kCullBlock - 1) / kCullBlock;
    SurfaceMesh* bandOcc = occ ? &band.occluder : nullptr;
    if (occ) {
      // A part, and the row that passes it: 8 facets over 9 samples a patch.
      const size_t facets = kOccluderPart + 8 * static_cast<size_t>(PU);
      band.occluder.triangles.reserve(facets);
      band.occluder.positions.reserve(facets / 8 * 9);
    }
    std::vector<uint8_t> blockCulled(blocksU);
    for (int pv = pv0; pv < pv1; ++pv) {
      if (pv % kCullBlock == 0)
        for (int bu = 0; bu < blocksU; ++bu) {
          const int pu0 = bu * kCullBlock;
          blockCulled[bu] = BoxOutside(pu0, std::min(pu0 + kCullBlock - 1, PU - 1) + 3, pv,
                                       std::min(pv + kCullBlock - 1, PV - 1) + 3);
        }
      for (int pu = 0; pu < PU; ++pu) {
        const size_t k = static_cast<size_t>(pv) * PU + pu;
        if (blockCulled[pu / kCullBlock] || (!inFar_.empty() && inFar_[k])) continue;
        const PatchMeasure m =
            MeasurePatch(surface_, camera_, planes_, pu, pv, basesU_[pu], basesV_[pv], bandOcc);
        ++band.measured;
        if (m.culled) continue;
        band.list.push_back(m);
        band.patch.push_back(static_cast<uint32_t>(k));
      }
      if (occ && (pv + 1 == pv1 || band.occluder.triangles.size() >= kOccluderPart)) {
        RasterizeDepthInto(band.depth, band.occluder, halfCam_);
        band.occluder.positions.clear();
        band.occluder.triangles.clear();
      }
    }
  }

  const terrain::BSplineSurface& surface_;
  const terrain::Camera& camera_;
  const std::array<terrain::Plane, 5>& planes_;
  const terrain::Camera& halfCam_;
  const BigVector<uint8_t>& inFar_;
  std::vector<std::array<terrain::SpanBasis, 3>> basesU_, basesV_;
};

// What the occluder hides: patches (MarkOccluded) and far blocks whose
// control box it hides get one quad; then its blocks of one sample, with
// which facets are tested sample by sample (one sample all round for
// safety), which lets small facets near an occluder's edge go too.
void ApplyOccluder(const DepthRaster& occluderDepth, const terrain::BSplineSurface& surface,
                   const terrain::Camera& camera, const terrain::Camera& halfCam, int threads,
                   PatchPlans& out, TessellationStats& stats) {
  const OccluderBlocks blocks = BlocksOf(occluderDepth, kOccluderBlock / 2);
  stats.patchesOccluded =
      MarkOccluded(out.measures, surface.patchesU(), surface, camera, halfCam, blocks, threads);
  for (FarBlock& fb : out.far)
    if (blocks.Hides(fb.halfBox, fb.nearest, false)) {
      fb.plan = {1, 1};
      stats.patchesOccluded += fb.size * fb.size;
    }
  out.occluder = BlocksOf(occluderDepth, 1);
}

}  // namespace

glm::dvec2 ProjectClamped(const terrain::Camera& cam, const glm::dvec3& p) {
  if (cam.orthographic()) return cam.Project(p).px;  // parallel rays: no depth to clamp
  glm::dvec3 d = p - cam.eye();
  double z = std::max(glm::dot(d, cam.forward()), cam.nearM());
  return {cam.width() / 2.0 + cam.focalPx() * glm::dot(d, cam.right()) / z,
          cam.height() / 2.0 - cam.focalPx() * glm::dot(d, cam.up()) / z};
}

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

std::array<glm::dvec3, 8> ControlBox(const terrain::ControlNet& net, int i0, int i1, int j0, int j1,
                                     double zLo, double zHi) {
  std::array<glm::dvec3, 8> corners;
  for (int c = 0; c < 8; ++c)
    corners[c] = {net.xs[c & 1 ? i1 : i0], net.ys[c & 2 ? j1 : j0], c & 4 ? zHi : zLo};
  return corners;
}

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

int PowerOfTwoNearest(double x) {
  return 1 << terrain::NearestPowerOfTwoExponent(x);
}

// Subdivision counts from a measure: enough sub-cells for the projected area
// at the target facet size, shaped to the projected aspect, with edges no
// longer than maxEdgePx, and fine enough that the screen-space curvature keeps
// linear interpolation within maxErrorPx. Coarse (back-facing or hidden)
// patches only need the error bound.
PatchPlan PlanFromMeasure(const PatchMeasure& m, const Budget& budget, bool* capped,
                          glm::dvec2* counts) {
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
  const double target = budget.maxErrorPx * (m.folds ? kFoldErrorSafety : kErrorSafety);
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

PatchPlans MeasureAndPlan(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                          const TessellationParams& params, bool farBlocks,
                          TessellationStats& stats) {
  const int PU = surface.patchesU(), PV = surface.patchesV();
  stats.patches = PU * PV;
  PatchPlans out;
  out.budget = BudgetOf(params);
  const std::array<terrain::Plane, 5> planes = camera.FrustumPlanes();
  const int threads = params.threads > 0 ? params.threads : StageThreads();
  const size_t patches = static_cast<size_t>(PU) * PV;
  out.measures.Reset(patches);
  // The occluder is rasterized at half resolution (the same frustum, one
  // sample per 2 x 2 pixels).
  const terrain::Camera halfCam = HalfCamera(camera);
  const bool occ = params.occlusionCulling;
  DepthRaster occluderDepth;
  if (occ) occluderDepth = EmptyRaster(halfCam);
  if (farBlocks) {
    out.inFar.assign(patches, 0);
    out.far = PlanFarBlocks(surface, camera, planes, halfCam, out.budget, threads,
                            occ ? &occluderDepth : nullptr, out.inFar);
  }
  BandMeasurer(surface, camera, planes, halfCam, out.inFar)
      .Measure(threads, occ ? &occluderDepth : nullptr, out.measures, stats);
  if (occ) ApplyOccluder(occluderDepth, surface, camera, halfCam, threads, out, stats);
  out.plans.assign(patches, {});
  for (size_t e = 0; e < out.measures.list.size(); ++e) {
    bool capped = false;
    out.plans[out.measures.patch[e]] = PlanFromMeasure(out.measures.list[e], out.budget, &capped);
    if (capped) ++stats.patchesCapped;
  }
  size_t far = 0;
  for (const FarBlock& fb : out.far) far += static_cast<size_t>(fb.size) * fb.size;
  stats.patchesCulled = static_cast<int>(patches - out.measures.list.size() - far);
  return out;
}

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

}  // namespace penrelief::mesh
