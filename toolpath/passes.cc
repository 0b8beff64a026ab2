// Strokes wider than the pen as several offset passes, and the ink coverage
// that says where the pen may travel down without marking white paper.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <unordered_set>

#include "core/segment.h"
#include "toolpath/toolpath.h"

namespace penrelief::toolpath {

namespace {

// The coverage raster's size limit (bytes): big areas get a coarser raster.
constexpr double kMaxPixels = 64e6;
// Validated widths keep passes below this; it bounds the loop all the same.
constexpr int kMaxPasses = 10000;

glm::dvec2 LeftNormal(glm::dvec2 a, glm::dvec2 b) {
  glm::dvec2 v = b - a;
  double len = glm::length(v);
  return len > 0 ? glm::dvec2(-v.y, v.x) / len : glm::dvec2(0.0);
}

// One pass of a stroke: offset `off[i]` on segment i, over segments [s0, s1).
std::vector<glm::dvec2> OffsetRun(const glm::dvec2* p, const std::vector<double>& off, uint32_t s0,
                                  uint32_t s1) {
  std::vector<glm::dvec2> out;
  out.reserve(s1 - s0 + 2);
  glm::dvec2 prevN = LeftNormal(p[s0], p[s0 + 1]);
  out.push_back(p[s0] + prevN * off[s0]);
  for (uint32_t i = s0 + 1; i < s1; ++i) {
    const glm::dvec2 n = LeftNormal(p[i], p[i + 1]);
    const double c = 1.0 + glm::dot(prevN, n);
    if (off[i] == off[i - 1] && c > 0.5) {
      out.push_back(p[i] + (prevN + n) * (off[i] / c));  // miter, at most 2x the offset
    } else {
      out.push_back(p[i] + prevN * off[i - 1]);
      out.push_back(p[i] + n * off[i]);
    }
    prevN = n;
  }
  out.push_back(p[s1] + prevN * off[s1 - 1]);
  return out;
}

}  // namespace

std::vector<PenPath> SplitIntoPasses(const Drawing& d, double pen, int64_t* passCount) {
  std::vector<PenPath> out;
  out.reserve(d.lines.size());
  int64_t passes = 0;
  std::vector<double> off;
  for (uint32_t li = 0; li < d.lines.size(); ++li) {
    const Drawing::Line& l = d.lines[li];
    const glm::dvec2* p = d.pts.data() + l.first;
    const float* w = d.widthMm.data() + l.first;
    const uint32_t segs = l.count - 1;
    double maxW = 0;
    for (uint32_t i = 0; i < segs; ++i) maxW = std::max(maxW, static_cast<double>(w[i]));
    const int n = std::clamp(static_cast<int>(std::ceil(maxW / pen - 1e-6)), 1, kMaxPasses);
    if (n == 1) {
      out.push_back({{p, p + l.count}, li, l.layer, 1});
      ++passes;
      continue;
    }
    // Nominal offsets span the widest band exactly: outer edges at +-maxW/2.
    const double step = (maxW - pen) / (n - 1);
    struct Piece {
      std::vector<glm::dvec2> pts;
      bool full;
    };
    std::vector<Piece> pieces;
    for (int k = 0; k < n; ++k) {
      const double nominal = (k - 0.5 * (n - 1)) * step;
      const double mag = std::fabs(nominal);
      off.assign(segs, 0.0);
      std::vector<uint8_t> active(segs, 0);
      for (uint32_t i = 0; i < segs; ++i) {
        const double half = std::max(0.0, 0.5 * w[i] - 0.5 * pen);  // reach of a pass centre
        const bool innermost = mag <= 0.5 * step + 1e-12;
        if (innermost) {
          // The centre pass, or the pair either side of the centre line: the
          // right one of the pair is needed only where the band is wider than the pen.
          active[i] = n % 2 == 1 || nominal < 0 || half > 1e-9;
        } else {
          active[i] = half > mag - step + 1e-9;  // inner passes stop short of the band's edge
        }
        off[i] = std::copysign(std::min(mag, half), nominal);
      }
      for (uint32_t s = 0; s < segs;) {
        if (!active[s]) {
          ++s;
          continue;
        }
        uint32_t e = s;
        while (e < segs && active[e]) ++e;
        pieces.push_back({OffsetRun(p, off, s, e), s == 0 && e == segs});
        ++passes;
        s = e;
      }
    }
    // Passes the whole length long are joined back and forth across the stroke.
    PenPath joined{{}, li, l.layer, 0};
    bool forward = true;
    for (Piece& piece : pieces) {
      if (!piece.full) continue;
      if (!forward) std::reverse(piece.pts.begin(), piece.pts.end());
      joined.pts.insert(joined.pts.end(), piece.pts.begin(), piece.pts.end());
      ++joined.passes;
      forward = !forward;
    }
    if (!joined.pts.empty()) out.push_back(std::move(joined));
    for (Piece& piece : pieces)
      if (!piece.full) out.push_back({std::move(piece.pts), li, l.layer, 1});
  }
  if (passCount) *passCount = passes;
  return out;
}

InkCoverage::InkCoverage(const std::vector<PenPath>& paths, double pen, double areaW, double areaH,
                         double pxPerMm)
    : pxPerMm_(std::min(pxPerMm, std::sqrt(kMaxPixels / std::max(1.0, areaW * areaH)))),
      radiusMm_(std::max(0.0, 0.5 * pen - 0.5 / pxPerMm_)),
      penRadiusMm_(0.5 * pen) {
  pxPerMm = pxPerMm_;
  w_ = std::max(1, static_cast<int>(std::ceil(areaW * pxPerMm)));
  h_ = std::max(1, static_cast<int>(std::ceil(areaH * pxPerMm)));
  ink_.assign(static_cast<size_t>(w_) * h_, 0);
  // Every path is a pass of the pen: pixel centres within half the pen width
  // of it are inked. The test radius is half a pixel short of the rim.
  const double r = 0.5 * pen * pxPerMm;
  // Segments drawn more than once (repeated strokes, passes over each other)
  // are inked once.
  struct SegmentHash {
    size_t operator()(const std::array<double, 4>& s) const {
      size_t h = 0;
      for (double v : s) h = h * 1000003u ^ std::hash<double>()(v);
      return h;
    }
  };
  std::unordered_set<std::array<double, 4>, SegmentHash> done;
  const double r2 = r * r;
  auto stamp = [&](glm::dvec2 a, glm::dvec2 ab, double len2, int x, int y) {
    uint8_t& px = ink_[static_cast<size_t>(y) * w_ + x];
    ++pixelTests_;
    if (px) return;
    const glm::dvec2 c(x + 0.5, y + 0.5);
    if (SegmentDistance2(c.x, c.y, a.x, a.y, ab.x, ab.y, len2) <= r2) px = 1;
  };
  for (const PenPath& path : paths) {
    const std::vector<glm::dvec2>& pts = path.pts;
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
      glm::dvec2 pa = pts[i], pb = pts[i + 1];
      if (pb.x < pa.x || (pb.x == pa.x && pb.y < pa.y)) std::swap(pa, pb);
      if (!done.insert({pa.x, pa.y, pb.x, pb.y}).second) continue;
      const glm::dvec2 a = pts[i] * pxPerMm, b = pts[i + 1] * pxPerMm;
      const int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x, b.x) - r)));
      const int x1 = std::min(w_ - 1, static_cast<int>(std::ceil(std::max(a.x, b.x) + r)));
      const int y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y, b.y) - r)));
      const int y1 = std::min(h_ - 1, static_cast<int>(std::ceil(std::max(a.y, b.y) + r)));
      const glm::dvec2 ab = b - a;
      const double len2 = glm::dot(ab, ab);
      // Every pixel within r of the segment is within r of its line, so each
      // row (steep segments) or column (shallow ones) is scanned only over
      // r / sin of the angle either side of the line: work in proportion to
      // the length, not the bounding box.
      const bool steep = std::abs(ab.y) >= std::abs(ab.x);
      if (len2 == 0) {
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) stamp(a, ab, len2, x, y);
      } else if (steep) {
        const double half = r * std::sqrt(len2) / std::abs(ab.y) + 1e-9;
        for (int y = y0; y <= y1; ++y) {
          const double xl = a.x + (y + 0.5 - a.y) * ab.x / ab.y;
          const int xa = std::max(x0, static_cast<int>(std::floor(xl - half - 0.5)));
          const int xb = std::min(x1, static_cast<int>(std::ceil(xl + half - 0.5)));
          for (int x = xa; x <= xb; ++x) stamp(a, ab, len2, x, y);
        }
      } else {
        const double half = r * std::sqrt(len2) / std::abs(ab.x) + 1e-9;
        for (int x = x0; x <= x1; ++x) {
          const double yl = a.y + (x + 0.5 - a.x) * ab.y / ab.x;
          const int ya = std::max(y0, static_cast<int>(std::floor(yl - half - 0.5)));
          const int yb = std::min(y1, static_cast<int>(std::ceil(yl + half - 0.5)));
          for (int y = ya; y <= yb; ++y) stamp(a, ab, len2, x, y);
        }
      }
    }
  }
}

bool InkCoverage::Inked(double x, double y) const {
  const int px = static_cast<int>(std::floor(x * pxPerMm_));
  const int py = static_cast<int>(std::floor(y * pxPerMm_));
  if (px < 0 || py < 0 || px >= w_ || py >= h_) return false;
  return ink_[static_cast<size_t>(py) * w_ + px] != 0;
}

bool InkCoverage::Covers(glm::dvec2 a, glm::dvec2 b) const {
  // The pen's disc along the move, sampled at under a pixel: the centre line
  // and rings at its rim and half way. Points within the pen's reach of a or b
  // are inked by the pen standing there, which draws anyway.
  const double len = glm::distance(a, b);
  const double stepMm = 0.7 / pxPerMm_;
  const int steps = std::max(1, static_cast<int>(std::ceil(len / stepMm)));
  const double reach2 = penRadiusMm_ * penRadiusMm_;
  auto ok = [&](glm::dvec2 q) {
    const glm::dvec2 qa = q - a, qb = q - b;
    if (glm::dot(qa, qa) <= reach2 || glm::dot(qb, qb) <= reach2) return true;
    return Inked(q.x, q.y);
  };
  constexpr int kRim = 8;
  for (int s = 0; s <= steps; ++s) {
    const glm::dvec2 c = a + (b - a) * (static_cast<double>(s) / steps);
    if (!ok(c)) return false;
    for (int k = 0; k < kRim; ++k) {
      const double ang = k * (2 * std::numbers::pi / kRim);
      const glm::dvec2 dir(std::cos(ang), std::sin(ang));
      if (!ok(c + dir * radiusMm_) || !ok(c + dir * (0.5 * radiusMm_))) return false;
    }
  }
  return true;
}

}  // namespace penrelief::toolpath
