#include "render/mesh/far_blocks.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.h"
#include "render/mesh/occluder.h"

namespace penrelief::mesh {
namespace {

// The range and largest second differences of control heights i0..i1 x j0..j1.
struct ControlHeights {
  double zLo = std::numeric_limits<double>::infinity(), zHi = -zLo;
  double duu = 0, dvv = 0, duv = 0;
};

ControlHeights HeightsOf(const terrain::ControlNet& net, int i0, int i1, int j0, int j1) {
  const int nx = net.nx();
  ControlHeights h;
  for (int j = j0; j <= j1; ++j) {
    const double* row = &net.z[static_cast<size_t>(j) * nx];
    const double* next = j < j1 ? row + nx : nullptr;
    const double* prev = j > j0 ? row - nx : nullptr;
    for (int i = i0; i <= i1; ++i) {
      h.zLo = std::min(h.zLo, row[i]);
      h.zHi = std::max(h.zHi, row[i]);
      if (i > i0 && i < i1) h.duu = std::max(h.duu, std::abs(row[i - 1] - 2 * row[i] + row[i + 1]));
      if (prev && next) h.dvv = std::max(h.dvv, std::abs(prev[i] - 2 * row[i] + next[i]));
      if (next && i < i1)
        h.duv = std::max(h.duv, std::abs(next[i + 1] - next[i] - row[i + 1] + row[i]));
    }
  }
  return h;
}

// How far on screen a vertical step of one metre can move a point in the
// image, over PxPerMetre at its depth (in perspective the step also moves
// the depth, by up to the image's half-widths over the focal length).
double VerticalLift(const terrain::Camera& camera) {
  const glm::dvec3 &fw = camera.forward(), &rt = camera.right(), &up = camera.up();
  const double tx = camera.orthographic() ? 0.0 : 0.5 * camera.width() / camera.focalPx(),
               ty = camera.orthographic() ? 0.0 : 0.5 * camera.height() / camera.focalPx();
  return std::hypot(std::abs(rt.z) + tx * std::abs(fw.z), std::abs(up.z) + ty * std::abs(fw.z));
}

// Each chunk of top blocks gathers its own blocks and occluder facets.
struct Gathered {
  std::vector<FarBlock> far;
  SurfaceMesh occluder;
};

// Tries blocks top-down: a block wholly inside the frustum is planned from
// its 3 x 3 samples like a patch, with its curvature at least a bound from the
// control net (on a uniform net the surface's x and y are linear in u and v
// away from the clamped ends, so a facet leaves it only in z, by at most the
// second differences of the control heights, seen at the nearest corner of its
// control box; CellsWithin holds on any net), its counts rounded to powers of two so cells are
// whole patches; it is kept when those counts are at most its size, else its four quarters are
// tried, down to kFarMinLevel.
class FarPlanner {
 public:
  FarPlanner(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
             const std::array<terrain::Plane, 5>& planes, const terrain::Camera& halfCam,
             const Budget& budget, bool occluder, BigVector<uint8_t>& inFar)
      : surface_(surface),
        camera_(camera),
        planes_(planes),
        halfCam_(halfCam),
        budget_(budget),
        occluder_(occluder),
        inFar_(inFar),
        lift_(VerticalLift(camera)),
        jitter_(0.5 * (budget.jitterGrowth - 1.0)) {}

  void Try(Gathered& got, int pu, int pv, int level) const {
    const int PU = surface_.patchesU(), PV = surface_.patchesV();
    const int s = 1 << level;
    if (pu >= PU || pv >= PV) return;
    const bool inGrid = pu >= kFarEdgeMargin && pv >= kFarEdgeMargin &&
                        pu + s <= PU - kFarEdgeMargin && pv + s <= PV - kFarEdgeMargin;
    if (!inGrid) return Quarters(got, pu, pv, level);
    // The block's control nodes: its heights' range and second differences.
    const int i0 = pu, i1 = pu + s + 2, j0 = pv, j1 = pv + s + 2;
    const ControlHeights h = HeightsOf(surface_.net(), i0, i1, j0, j1);
    const std::array<glm::dvec3, 8> corners =
        ControlBox(surface_.net(), i0, i1, j0, j1, h.zLo, h.zHi);
    const FrustumSide side = SideOf(corners, planes_);
    if (side == FrustumSide::Outside) return;  // the patches' own tests cull each
    if (side == FrustumSide::Across) return Quarters(got, pu, pv, level);
    FarBlock fb{pu, pv, s, {}, {}, std::numeric_limits<double>::infinity()};
    for (const glm::dvec3& c : corners) {
      fb.nearest = std::min(fb.nearest, camera_.Depth(c));
      fb.halfBox.Extend(halfCam_.Project(c).px);
    }
    std::array<glm::dvec3, 9> samples;
    if (!Plan(fb, samples)) return Quarters(got, pu, pv, level);
    got.far.push_back(fb);
    for (int dv = 0; dv < s; ++dv)
      std::fill_n(inFar_.begin() + static_cast<ptrdiff_t>(pv + dv) * PU + pu, s, 1);
    if (occluder_) {
      const SidewaysBend bend = SidewaysBendOf(surface_.net(), i0, i1, j0, j1);
      AddOccluderFacets(samples, OccluderDrop(s, h.duu + bend.uu, h.duv, h.dvv + bend.vv),
                        got.occluder);
    }
  }

 private:
  void Quarters(Gathered& got, int pu, int pv, int level) const {
    if (level <= kFarMinLevel) return;
    const int h = (1 << level) / 2;
    for (int dv = 0; dv < 2; ++dv)
      for (int du = 0; du < 2; ++du) Try(got, pu + du * h, pv + dv * h, level - 1);
  }

  // The block's plan from its samples, in powers of two, refined until the
  // control net proves each cell within the error bound; false when the
  // block is better planned by its quarters.
  bool Plan(FarBlock& fb, std::array<glm::dvec3, 9>& samples) const {
    const int s = fb.size;
    PatchMeasure m;
    m.culled = false;
    std::array<terrain::SurfacePoint, 9> points;
    for (int b = 0; b < 3; ++b)
      for (int a = 0; a < 3; ++a)
        points[b * 3 + a] = surface_.Evaluate(fb.pu + 0.5 * s * a, fb.pv + 0.5 * s * b);
    MeasureSamples(points, camera_, m, samples);
    bool capped = false;
    glm::dvec2 counts;
    PatchPlan plan = PlanFromMeasure(m, budget_, &capped, &counts);
    if (capped || plan.nu > s || plan.nv > s) return false;
    plan.nu = std::min(PowerOfTwoNearest(counts.x), s);
    plan.nv = std::min(PowerOfTwoNearest(counts.y), s);
    // The samples may miss detail between them; the control net may not.
    const double limitM = budget_.maxErrorPx / (2.0 * lift_ * camera_.PxPerMetre(fb.nearest));
    while (!CellsWithin(surface_.net(), fb.pu, fb.pv, s, plan, jitter_, limitM)) {
      if (plan.nu == s && plan.nv == s) return false;
      plan.nu = std::min(2 * plan.nu, s);
      plan.nv = std::min(2 * plan.nv, s);
    }
    if (capped || plan.nu * plan.nv * kFarPatchesPerCell > s * s) return false;
    fb.plan = plan;
    return true;
  }

  const terrain::BSplineSurface& surface_;
  const terrain::Camera& camera_;
  const std::array<terrain::Plane, 5>& planes_;
  const terrain::Camera& halfCam_;
  const Budget& budget_;
  const bool occluder_;
  BigVector<uint8_t>& inFar_;
  const double lift_, jitter_;
};

}  // namespace

// Away from the clamped ends the surface over a cell is a convex combination
// of the control points around it (x and y too, on a graded net), so it lies within d of
// any plane that its control points lie within d of; so does every facet with
// its corners on that stretch of surface, however the cell is split, zipped to
// finer neighbours or jittered (the stretch reaches `jitter` of a cell
// further). The facets are then within 2 d of it.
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

std::vector<FarBlock> PlanFarBlocks(const terrain::BSplineSurface& surface,
                                    const terrain::Camera& camera,
                                    const std::array<terrain::Plane, 5>& planes,
                                    const terrain::Camera& halfCam, const Budget& budget,
                                    int threads, DepthRaster* occluder, BigVector<uint8_t>& inFar) {
  const FarPlanner planner(surface, camera, planes, halfCam, budget, occluder != nullptr, inFar);
  const int PU = surface.patchesU(), PV = surface.patchesV();
  const int top = 1 << kMaxBlockLevel, topsU = (PU + top - 1) / top, topsV = (PV + top - 1) / top;
  const size_t tops = static_cast<size_t>(topsU) * topsV;
  std::vector<PerThread<Gathered>> gathered(static_cast<size_t>(threads));
  // Chunks write disjoint patches of inFar; their blocks are merged in order.
  ForEachChunk(tops, threads, [&](size_t chunk, size_t begin, size_t end) {
    for (size_t t = begin; t < end; ++t)
      planner.Try(gathered[chunk].value, static_cast<int>(t % topsU) * top,
                  static_cast<int>(t / topsU) * top, kMaxBlockLevel);
  });
  std::vector<FarBlock> far;
  for (PerThread<Gathered>& g : gathered) {
    Gathered& got = g.value;
    far.insert(far.end(), got.far.begin(), got.far.end());
    if (occluder) RasterizeDepthInto(*occluder, got.occluder, halfCam);
  }
  return far;
}

}  // namespace penrelief::mesh
