#include "render/lines/visibility.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/parallel.h"

namespace penrelief::lines {
namespace {

constexpr double kStepSamples = 1.0;  // visibility is tested every mask sample
constexpr int kBisections = 5;

}  // namespace

VisibilityMask::VisibilityMask(mesh::DepthRaster raster, const terrain::Camera& camera,
                               double depthTolerance)
    : camera_(camera),
      width_(raster.width),
      height_(raster.height),
      ss_(raster.supersample),
      keep_(1.0 - depthTolerance),
      farthestInvDepth(std::move(raster.invDepth)) {
  // Separable 3 x 3 minimum of inverse depth (the farthest surface nearby), in
  // place, in bands of rows on the stage's threads; the loops have no branches
  // inside a row, so they vectorize.
  BigVector<float>& d = farthestInvDepth;
  const size_t w = static_cast<size_t>(width_);
  if (w == 0 || height_ == 0) return;
  const size_t h = static_cast<size_t>(height_);
  const size_t bands = std::clamp<size_t>(d.size() >> 20, 1, static_cast<size_t>(StageThreads()));
  auto rows = [&](size_t k) { return h * k / bands; };  // band k is rows rows(k)..rows(k + 1) - 1
  ForEachChunk(bands, static_cast<int>(bands), [&](size_t k, size_t, size_t) {
    std::vector<float> row(w);
    for (size_t y = rows(k); y < rows(k + 1); ++y) {
      float* r = &d[y * w];
      std::copy(r, r + w, row.begin());
      if (w == 1) continue;
      r[0] = std::min(row[0], row[1]);
      for (size_t x = 1; x + 1 < w; ++x) r[x] = std::min(std::min(row[x - 1], row[x]), row[x + 1]);
      r[w - 1] = std::min(row[w - 2], row[w - 1]);
    }
  });
  // The rows beside each band's first and last, as they are before any band changes them.
  std::vector<std::vector<float>> before(bands), after(bands);
  for (size_t k = 0; k < bands; ++k) {
    if (rows(k) > 0) before[k].assign(&d[(rows(k) - 1) * w], &d[rows(k) * w]);
    if (rows(k + 1) < h) after[k].assign(&d[rows(k + 1) * w], &d[(rows(k + 1) + 1) * w]);
  }
  ForEachChunk(bands, static_cast<int>(bands), [&](size_t k, size_t, size_t) {
    std::vector<float> above = before[k], here(w);
    for (size_t y = rows(k); y < rows(k + 1); ++y) {
      float* r = &d[y * w];
      std::copy(r, r + w, here.begin());
      const float* below =
          y + 1 == rows(k + 1) ? (after[k].empty() ? nullptr : after[k].data()) : r + w;
      if (!above.empty() && below)
        for (size_t x = 0; x < w; ++x) r[x] = std::min(std::min(above[x], here[x]), below[x]);
      else if (!above.empty())
        for (size_t x = 0; x < w; ++x) r[x] = std::min(above[x], here[x]);
      else if (below)
        for (size_t x = 0; x < w; ++x) r[x] = std::min(here[x], below[x]);
      above.swap(here);
      here.resize(w);
    }
  });
}

bool VisibilityMask::Visible(const glm::dvec3& world) const {
  terrain::ScreenPoint s = camera_.Project(world);
  if (!(s.depth > camera_.nearM())) return false;
  return VisibleAt(s.px, 1.0 / s.depth);
}

namespace {

// The visible pieces of strokes first..end - 1 of `in`, appended to `out`.
void ClipStrokes(const StrokeSet& in, size_t first, size_t end, const VisibilityMask& mask,
                 const terrain::Camera& camera, StrokeSet& out, ClipStats& stats) {
  const double ss = mask.supersample();
  size_t samples = 0;  // not in `stats`: the threads' counters share a cache line
  std::vector<glm::dvec3> pts;
  std::vector<float> ws;
  std::vector<glm::dvec2> page;
  auto flush = [&](StrokeClass cls) {
    if (pts.size() >= 2) {
      ws.back() = ws[ws.size() - 2];  // the last vertex repeats its segment's width
      out.Add(cls, pts, ws, page);
    }
    pts.clear();
    ws.clear();
    page.clear();
  };
  for (size_t si = first; si < end; ++si) {
    const StrokeSet::Stroke& s = in.strokes[si];
    bool open = false;
    auto addPoint = [&](const glm::dvec3& p, glm::dvec2 px, float w) {
      pts.push_back(p);
      ws.push_back(w);
      page.push_back(camera.PageFromScreen(px));
    };
    // Each vertex is projected once: a segment's end is the next one's start.
    terrain::ScreenPoint pb = camera.Project(in.world[s.first]);
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i) {
      const glm::dvec3 a = in.world[i], b = in.world[i + 1];
      const float wa = in.widthPt[i], wb = in.widthPt[i + 1];
      const terrain::ScreenPoint pa = pb;
      pb = camera.Project(b);
      const bool inFront = pa.depth > camera.nearM() && pb.depth > camera.nearM();
      // In front of the near plane, walk the segment in screen space, where
      // 1/depth is affine: screen parameter u is 3D parameter
      // t = u wb / ((1 - u) wa + u wb). Otherwise sample in 3D.
      const double ia = inFront ? 1.0 / pa.depth : 0.0, ib = inFront ? 1.0 / pb.depth : 0.0;
      auto toT = [&](double u) { return inFront ? u * ib / ((1.0 - u) * ia + u * ib) : u; };
      auto at = [&](double u) { return a + (b - a) * toT(u); };
      auto vis = [&](double u) {
        ++samples;
        if (!inFront) return mask.Visible(a + (b - a) * u);
        return mask.VisibleAt(pa.px + (pb.px - pa.px) * u, ia + (ib - ia) * u);
      };
      // Enough samples that consecutive ones are one mask sample apart on screen.
      double lenPx = inFront ? glm::length(pb.px - pa.px)
                             : static_cast<double>(camera.width() + camera.height());
      int n = std::max(1, static_cast<int>(std::ceil(lenPx * ss / kStepSamples)));
      n = std::min(n, 1 << 16);
      bool prev = vis(0.0);
      if (!prev && open) {  // the last segment ended visible and this one starts hidden
        flush(s.cls);
        open = false;
      }
      if (prev && !open) {
        addPoint(a, pa.px, wa);
        open = true;
      }
      for (int k = 1; k <= n; ++k) {
        double t0 = static_cast<double>(k - 1) / n, t1 = static_cast<double>(k) / n;
        bool cur = vis(t1);
        if (cur != prev) {
          double lo = t0, hi = t1;
          for (int it = 0; it < kBisections; ++it) {
            double mid = 0.5 * (lo + hi);
            (vis(mid) == prev ? lo : hi) = mid;
          }
          double sc = prev ? lo : hi;
          glm::dvec3 cut = at(sc);
          addPoint(cut, camera.Project(cut).px, wa);  // a cut keeps its segment's width
          if (prev) flush(s.cls);
          open = !prev;
        }
        prev = cur;
      }
      if (prev) addPoint(b, pb.px, wb);
    }
    flush(s.cls);
  }
  stats.samples += samples;
}

// `part`'s strokes after `out`'s.
void Append(StrokeSet& out, const StrokeSet& part) {
  const uint32_t base = static_cast<uint32_t>(out.world.size());
  for (StrokeSet::Stroke s : part.strokes) {
    s.first += base;
    out.strokes.push_back(s);
  }
  out.world.insert(out.world.end(), part.world.begin(), part.world.end());
  out.page.insert(out.page.end(), part.page.begin(), part.page.end());
  out.widthPt.insert(out.widthPt.end(), part.widthPt.begin(), part.widthPt.end());
}

}  // namespace

// Strokes are clipped in chunks on the stage's threads, each on its own, and
// joined in order, so the pieces are the same on any number.
StrokeSet ClipToVisible(const StrokeSet& in, const VisibilityMask& mask,
                        const terrain::Camera& camera, ClipStats* statsOut) {
  // Below this many points a thread costs more than it saves.
  const std::vector<size_t> cut =
      StrokeRuns(in, size_t{1} << 14, static_cast<size_t>(StageThreads()));
  StrokeSet out;
  out.pageWidthMm = camera.pageWidthMm();
  out.pageHeightMm = camera.pageHeightMm();
  // Visible pieces rarely hold more points than the candidates (cuts add a few).
  out.world.reserve(in.world.size() + in.world.size() / 8);
  out.page.reserve(in.world.size() + in.world.size() / 8);
  out.widthPt.reserve(in.world.size() + in.world.size() / 8);
  // The first run clips straight into `out`, the others into parts appended after it.
  std::vector<PerThread<StrokeSet>> parts(cut.size() - 1);
  std::vector<ClipStats> stats(parts.size());
  ForEachChunk(parts.size(), static_cast<int>(parts.size()), [&](size_t k, size_t, size_t) {
    StrokeSet& into = k == 0 ? out : parts[k].value;
    if (k > 0) {
      auto firstPoint = [&](size_t si) {
        return si < in.strokes.size() ? in.strokes[si].first : in.world.size();
      };
      const size_t points = firstPoint(cut[k + 1]) - firstPoint(cut[k]);
      into.world.reserve(points + points / 8);
      into.page.reserve(points + points / 8);
      into.widthPt.reserve(points + points / 8);
      into.strokes.reserve(cut[k + 1] - cut[k]);
    }
    ClipStrokes(in, cut[k], cut[k + 1], mask, camera, into, stats[k]);
  });
  ClipStats total;
  for (size_t k = 0; k < parts.size(); ++k) {
    if (k > 0) Append(out, parts[k].value);
    parts[k].value = {};
    total.samples += stats[k].samples;
  }
  if (statsOut) *statsOut = total;
  return out;
}

std::array<double, kStrokeClassCount> PageLengthMm(const StrokeSet& strokes) {
  std::array<double, kStrokeClassCount> len{};
  if (!strokes.HasPage()) return len;
  for (const StrokeSet::Stroke& s : strokes.strokes)
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i)
      len[static_cast<int>(s.cls)] += glm::length(strokes.page[i + 1] - strokes.page[i]);
  return len;
}

}  // namespace penrelief::lines
