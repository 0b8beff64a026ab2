#include "render/lines/hachures.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <span>

#include "core/timer.h"
#include "render/lines/fall_lines.h"
#include "render/lines/stroke_io.h"

namespace penrelief::lines {
namespace {

constexpr double kMinGapPen = 0.8;        // lines never nearer than this many line widths
constexpr double kMaxTurnCos = 0.7071;    // a line ends where one step turns more than 45 degrees
constexpr int kMaxStepsPerHalf = 200000;  // a fall line strictly descends; this only bounds work

// A point of a fall line: on the page, on the surface, and its tone.
struct Node {
  glm::dvec2 page{0.0};
  glm::dvec3 world{0.0};
  glm::dvec2 uv{0.0};
  double tone = 0.0;
};

// The points of accepted lines, bucketed on the page for distance queries.
class PageGrid {
 public:
  PageGrid(double widthMm, double heightMm, double cellMm)
      : cell_(cellMm),
        nx_(std::max(1, static_cast<int>(std::ceil(widthMm / cellMm)))),
        ny_(std::max(1, static_cast<int>(std::ceil(heightMm / cellMm)))),
        cells_(static_cast<size_t>(nx_) * ny_) {}

  void Add(glm::dvec2 q) {
    int cx = std::clamp(static_cast<int>(q.x / cell_), 0, nx_ - 1);
    int cy = std::clamp(static_cast<int>(q.y / cell_), 0, ny_ - 1);
    cells_[static_cast<size_t>(cy) * nx_ + cx].push_back(glm::vec2(q));
  }
  // Whether some stored point lies closer than r to q.
  bool Near(glm::dvec2 q, double r) const {
    int x0 = std::max(0, static_cast<int>((q.x - r) / cell_));
    int x1 = std::min(nx_ - 1, static_cast<int>((q.x + r) / cell_));
    int y0 = std::max(0, static_cast<int>((q.y - r) / cell_));
    int y1 = std::min(ny_ - 1, static_cast<int>((q.y + r) / cell_));
    const float r2 = static_cast<float>(r * r);
    const glm::vec2 qf(q);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        for (const glm::vec2& p : cells_[static_cast<size_t>(y) * nx_ + x]) {
          glm::vec2 d = p - qf;
          if (d.x * d.x + d.y * d.y < r2) return true;
        }
    return false;
  }

 private:
  double cell_;
  int nx_, ny_;
  std::vector<std::vector<glm::vec2>> cells_;
};

class Tracer {
 public:
  Tracer(const terrain::BSplineSurface& s, const terrain::Camera& cam,
         const mesh::DepthRaster& depth, const VisibilityMask& mask, const StyleParams& style,
         const HachureParams& prm, const PageCoverage* others)
      : others_(others),
        s_(s),
        cam_(cam),
        depth_(depth),
        mask_(mask),
        style_(style),
        prm_(prm),
        light_(mesh::LightVector(style.lightAzimuthDeg, style.lightAltitudeDeg)),
        pageOrigin_(cam.PageFromScreen({0, 0})),
        grid_(cam.pageWidthMm(), cam.pageHeightMm(), 2.0 * prm.penWidthMm) {}

  // The visible surface point under a page position, with its tone.
  std::optional<Node> Lift(glm::dvec2 q) {
    glm::dvec2 px = (q - pageOrigin_) / cam_.mmPerPx();
    double sx = px.x * depth_.supersample, sy = px.y * depth_.supersample;
    if (!(sx >= 0 && sy >= 0 && sx < depth_.width && sy < depth_.height)) return std::nullopt;
    float inv = depth_.invDepth[depth_.Index(static_cast<int>(sx), static_cast<int>(sy))];
    if (!(inv > 0)) return std::nullopt;
    ++stats.seedsTried;
    glm::dvec3 dir = cam_.RayDirection(px);
    std::optional<RayHit> hit =
        RefineRayHit(s_, cam_.RayOrigin(px), dir, 1.0 / inv / glm::dot(dir, cam_.forward()));
    if (!hit) return std::nullopt;
    return Check(hit->uv);
  }

  // The node at uv when it may be drawn: visible, facing the eye, on the
  // page, dark enough; nullopt otherwise. Not tested against other lines.
  std::optional<Node> Check(glm::dvec2 uv) const {
    terrain::SurfacePoint sp = s_.Evaluate(uv.x, uv.y);
    terrain::ScreenPoint sc = cam_.Project(sp.p);
    if (!(sc.depth > cam_.nearM())) return std::nullopt;
    if (glm::dot(sp.normal, cam_.ToEye(sp.p)) <= 0.0) return std::nullopt;
    if (!mask_.VisibleAt(sc.px, 1.0 / sc.depth)) return std::nullopt;
    Node n{cam_.PageFromScreen(sc.px), sp.p, uv, HachureTone(sp.normal, light_, style_)};
    if (!(n.page.x >= 0 && n.page.y >= 0 && n.page.x <= cam_.pageWidthMm() &&
          n.page.y <= cam_.pageHeightMm()))
      return std::nullopt;
    if (others_) n.tone = ToneLeft(n.tone, others_->At(n.page));
    if (!(n.tone >= prm_.minTone)) return std::nullopt;
    return n;
  }

  // Page millimetres per ground metre across the view at a depth.
  double MmPerMetre(double depth) const { return cam_.mmPerPx() * cam_.PxPerMetre(depth); }

  // Follows the fall line from `seed` downhill (sign 1) or uphill (-1).
  void TraceHalf(const Node& seed, int sign, std::vector<Node>& out) {
    FallStepParams fp;
    fp.minSlope = style_.minSlope;
    Node at = seed;
    double h = HUGE_VAL;
    // Page mm per ground metre along the line, from the last step (the view
    // foreshortens the ground; across the view it is MmPerMetre).
    double along = 0.0;
    glm::dvec2 lastDir(0.0);
    for (int step = 0; step < kMaxStepsPerHalf; ++step) {
      double across = MmPerMetre(cam_.Depth(at.world));
      double scale = std::clamp(along, across / 64.0, across);
      if (!(along > 0.0)) scale = across;
      fp.maxStepM = prm_.maxStepPen * prm_.penWidthMm / scale;
      fp.tolM = prm_.tolerancePen * prm_.penWidthMm / across;
      fp.minStepM = 1e-4 * prm_.penWidthMm / across;
      std::optional<glm::dvec2> uv = FallStep(s_, at.uv, sign, h, fp);
      if (!uv) return;
      std::optional<Node> n = Check(*uv);
      if (!n) return;
      if (grid_.Near(n->page, LayoutForTone(n->tone, style_, prm_).testMm)) return;
      // Flows that meet at a thalweg (or part at a crest) turn sharply; the
      // stiff field there would make the integration zigzag along it.
      glm::dvec2 dir = glm::dvec2(n->world - at.world);
      if (glm::dot(dir, lastDir) < kMaxTurnCos * glm::length(dir) * glm::length(lastDir)) return;
      lastDir = dir;
      ++stats.steps;
      double ground = glm::length(dir);
      if (ground > 0.0) along = glm::distance(n->page, at.page) / ground;
      out.push_back(*n);
      at = *n;
    }
  }

  // Traces the whole fall line through a seed and appends it to the lines;
  // false when it is shorter than the minimum (then it is dropped).
  bool TraceLine(const Node& seed) {
    up_.clear();
    down_.clear();
    TraceHalf(seed, -1, up_);
    TraceHalf(seed, 1, down_);
    double len = 0.0;
    for (size_t i = 1; i < up_.size(); ++i) len += glm::distance(up_[i - 1].page, up_[i].page);
    for (size_t i = 1; i < down_.size(); ++i)
      len += glm::distance(down_[i - 1].page, down_[i].page);
    if (!up_.empty()) len += glm::distance(up_[0].page, seed.page);
    if (!down_.empty()) len += glm::distance(down_[0].page, seed.page);
    if (len < prm_.minLengthMm) {
      ++stats.dropped;
      return false;
    }
    size_t first = nodes_.size();
    nodes_.insert(nodes_.end(), up_.rbegin(), up_.rend());
    nodes_.push_back(seed);
    nodes_.insert(nodes_.end(), down_.begin(), down_.end());
    lineStart_.push_back(nodes_.size());
    std::span<const Node> line(nodes_.data() + first, nodes_.size() - first);
    stats.lengthMm += len;
    ++stats.lines;
    // The grid keeps points along the line at most a quarter of the local
    // d_test apart (half a pen width where that is less), placed between the
    // integration points where steps are longer: a line then shows within 3%
    // of d_test, and queries scan few points.
    grid_.Add(line[0].page);
    for (size_t i = 1; i < line.size(); ++i) {
      glm::dvec2 a = line[i - 1].page, b = line[i].page;
      double keep =
          std::max(0.5 * prm_.penWidthMm, 0.25 * LayoutForTone(line[i].tone, style_, prm_).testMm);
      int pieces = static_cast<int>(std::ceil(glm::distance(a, b) / keep));
      for (int k = 1; k <= pieces; ++k) grid_.Add(glm::mix(a, b, static_cast<double>(k) / pieces));
    }
    return true;
  }

  // A seed beside line point `p` on side `side`, at the separation for the
  // tone between them; nullopt where it would crowd another line.
  std::optional<Node> SeedBeside(const Node& p, glm::dvec2 normal, int side) {
    double d = LayoutForTone(p.tone, style_, prm_).sepMm;
    glm::dvec2 q = p.page + static_cast<double>(side) * d * normal;
    if (grid_.Near(q, 0.99 * d)) return std::nullopt;
    std::optional<Node> n = Lift(q);
    if (!n) return std::nullopt;
    double d2 = 0.5 * (d + LayoutForTone(n->tone, style_, prm_).sepMm);
    if (d2 > 1.02 * d) {
      n = Lift(p.page + static_cast<double>(side) * d2 * normal);
      if (!n || grid_.Near(n->page, 0.99 * d2)) return std::nullopt;
    }
    return n;
  }

  bool FreeSeed(const Node& n) const {
    return !grid_.Near(n.page, 0.99 * LayoutForTone(n.tone, style_, prm_).sepMm);
  }

  void Run(StrokeSet& out) {
    // Jobard and Lefer: each line, in order of acceptance, seeds new lines at
    // d_sep on both sides along its length; when none is left, the next free
    // point of a scan of the page starts a new region.
    std::vector<Node> scan;
    const double pitch = prm_.seedScanPen * prm_.penWidthMm;
    for (double y = 0.5 * pitch; y < cam_.pageHeightMm(); y += pitch)
      for (double x = 0.5 * pitch; x < cam_.pageWidthMm(); x += pitch)
        if (std::optional<Node> n = Lift({x, y})) scan.push_back(*n);
    std::deque<size_t> queue;
    for (const Node& s : scan) {
      if (!FreeSeed(s) || !TraceLine(s)) continue;
      queue.push_back(lineStart_.size() - 2);
      while (!queue.empty()) {
        size_t li = queue.front();
        queue.pop_front();
        const size_t a = lineStart_[li], b = lineStart_[li + 1];
        double since = HUGE_VAL;
        // nodes_ grows as lines are added: index it, never hold references.
        for (size_t i = a; i < b; ++i) {
          if (i > a) since += glm::distance(nodes_[i - 1].page, nodes_[i].page);
          if (since <
              std::max(prm_.penWidthMm, 0.5 * LayoutForTone(nodes_[i].tone, style_, prm_).sepMm))
            continue;
          since = 0.0;
          glm::dvec2 t = nodes_[std::min(i + 1, b - 1)].page - nodes_[i > a ? i - 1 : a].page;
          double tl = glm::length(t);
          if (!(tl > 0)) continue;
          glm::dvec2 normal(-t.y / tl, t.x / tl);
          Node p = nodes_[i];
          for (int side : {1, -1}) {
            std::optional<Node> seed = SeedBeside(p, normal, side);
            if (seed && TraceLine(*seed)) queue.push_back(lineStart_.size() - 2);
          }
        }
      }
    }
    Emit(out);
  }

  void Emit(StrokeSet& out) const {
    std::vector<glm::dvec3> pts;
    std::vector<glm::dvec2> page;
    std::vector<float> ws;
    auto flush = [&] {
      if (pts.size() >= 2) {
        ws.back() = ws[ws.size() - 2];
        out.Add(StrokeClass::FormLine, pts, ws, page);
      }
      pts.clear();
      page.clear();
      ws.clear();
    };
    auto push = [&](const glm::dvec3& w, glm::dvec2 p, double tone) {
      pts.push_back(w);
      page.push_back(p);
      ws.push_back(
          static_cast<float>(LayoutForTone(tone, style_, prm_).widthMm / terrain::kMmPerPt));
    };
    const double dash = prm_.strokeLengthMm, gap = 0.5 * dash;
    for (size_t li = 0; li + 1 < lineStart_.size(); ++li) {
      std::span<const Node> L(nodes_.data() + lineStart_[li], lineStart_[li + 1] - lineStart_[li]);
      if (dash <= 0.0) {
        for (const Node& n : L) push(n.world, n.page, n.tone);
        flush();
        continue;
      }
      // Davis's short strokes: dashes staggered from line to line by the golden ratio.
      const double period = dash + gap;
      double phase = std::fmod(0.6180339887498949 * static_cast<double>(li), 1.0) * period;
      double s = phase;  // position within the period at L[0]
      bool inDash = s < dash;
      if (inDash) push(L[0].world, L[0].page, L[0].tone);
      for (size_t i = 1; i < L.size(); ++i) {
        double seg = glm::distance(L[i - 1].page, L[i].page);
        double done = 0.0;
        while (true) {
          double toEdge = (inDash ? dash : period) - s;
          if (toEdge > seg - done) break;
          done += toEdge;
          double f = seg > 0 ? done / seg : 0.0;
          glm::dvec3 w = glm::mix(L[i - 1].world, L[i].world, f);
          glm::dvec2 p = glm::mix(L[i - 1].page, L[i].page, f);
          double tone = glm::mix(L[i - 1].tone, L[i].tone, f);
          if (inDash) {
            push(w, p, tone);
            flush();
            s = dash;
          } else {
            s = 0.0;
            push(w, p, tone);
          }
          inDash = !inDash;
        }
        s += seg - done;
        if (inDash) push(L[i].world, L[i].page, L[i].tone);
      }
      flush();
    }
  }

  HachureStats stats;

 private:
  const PageCoverage* others_;
  const terrain::BSplineSurface& s_;
  const terrain::Camera& cam_;
  const mesh::DepthRaster& depth_;
  const VisibilityMask& mask_;
  const StyleParams& style_;
  const HachureParams& prm_;
  glm::dvec3 light_;
  glm::dvec2 pageOrigin_;
  PageGrid grid_;
  std::vector<Node> up_, down_;          // scratch of TraceLine
  std::vector<Node> nodes_;              // every kept line, one after another
  std::vector<size_t> lineStart_ = {0};  // line k is nodes_[lineStart_[k], lineStart_[k + 1])
};

}  // namespace

double HachureTone(const glm::dvec3& n, const glm::dvec3& light, const StyleParams& style) {
  return std::clamp(FormLineWidth(n, light, style) / style.maxWidthPt, 0.0, 1.0);
}

ToneLayout LayoutForTone(double tone, const StyleParams& style, const HachureParams& prm) {
  const double pen = prm.penWidthMm;
  const double widest = std::max(style.maxWidthPt * terrain::kMmPerPt, pen);
  const double lo = std::max(prm.minTone, 1e-3);
  // Lines may stand 0.8 pen widths apart (tone 1.25 by spacing alone): where
  // the tone is darkest the ink then closes up despite the gaps.
  const double t = std::clamp(tone * prm.density, lo, 1.0);
  ToneLayout l;
  switch (prm.tone) {
    case ToneMode::Spacing:
      l.widthMm = pen;
      l.sepMm = pen / std::clamp(tone * prm.density, lo, 1.0 / kMinGapPen);
      break;
    case ToneMode::Width:
      l.sepMm = widest;
      l.widthMm = t * widest;
      break;
    case ToneMode::Both:
      l.widthMm = pen + (widest - pen) * t;
      l.sepMm = l.widthMm / t;
      break;
  }
  l.testMm = std::max(prm.testRatio * l.sepMm, kMinGapPen * l.widthMm);
  return l;
}

void TraceHachures(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                   const mesh::DepthRaster& depth, const VisibilityMask& mask,
                   const StyleParams& style, const HachureParams& params, StrokeSet& out,
                   HachureStats* stats, const PageCoverage* others) {
  Timer timer;
  Tracer tracer(surface, camera, depth, mask, style, params, others);
  tracer.Run(out);
  tracer.stats.seconds = timer.Lap();
  if (stats) *stats = tracer.stats;
}

double PageCoverage::At(glm::dvec2 p) const {
  const int x = static_cast<int>(std::floor(p.x * pxPerMm)),
            y = static_cast<int>(std::floor(p.y * pxPerMm));
  if (x < 0 || y < 0 || x >= width || y >= height) return 0.0;
  return cover[static_cast<size_t>(y) * width + x];
}

namespace {

// A box blur of radius r pixels along rows (step 1) or columns (step w), in place.
void BoxBlur(std::vector<float>& v, int w, int h, int r, bool rows) {
  const int n = rows ? w : h, lines = rows ? h : w;
  std::vector<double> prefix(static_cast<size_t>(n) + 1);
  for (int l = 0; l < lines; ++l) {
    auto at = [&](int i) -> float& {
      return rows ? v[static_cast<size_t>(l) * w + i] : v[static_cast<size_t>(i) * w + l];
    };
    for (int i = 0; i < n; ++i)
      prefix[static_cast<size_t>(i) + 1] = prefix[static_cast<size_t>(i)] + at(i);
    for (int i = 0; i < n; ++i) {
      const int a = std::max(0, i - r), b = std::min(n, i + r + 1);
      at(i) = static_cast<float>((prefix[static_cast<size_t>(b)] - prefix[static_cast<size_t>(a)]) /
                                 (b - a));
    }
  }
}

}  // namespace

PageCoverage CoverageOf(const StrokeSet& strokes, unsigned classes, double pxPerMm) {
  PageCoverage c;
  c.pxPerMm = pxPerMm;
  c.width = std::max(1, static_cast<int>(std::ceil(strokes.pageWidthMm * pxPerMm)));
  c.height = std::max(1, static_cast<int>(std::ceil(strokes.pageHeightMm * pxPerMm)));
  c.cover = InkCover(strokes, classes, c.width, c.height, pxPerMm);
  const int r = std::max(1, static_cast<int>(std::lround(0.5 * PageCoverage::kBlurMm * pxPerMm)));
  for (int pass = 0; pass < 2; ++pass) {
    BoxBlur(c.cover, c.width, c.height, r, true);
    BoxBlur(c.cover, c.width, c.height, r, false);
  }
  return c;
}

double ToneLeft(double target, double cover) {
  if (!(cover < 1.0)) return 0.0;
  return std::clamp((target - cover) / (1.0 - cover), 0.0, 1.0);
}

Image ToneImage(const terrain::BSplineSurface& surface, const terrain::Camera& camera,
                const mesh::DepthRaster& depth, const StyleParams& style,
                const HachureParams& params) {
  Image img(camera.width(), camera.height(), 2, 255);
  for (size_t i = 1; i < img.pixels.size(); i += 2) img.pixels[i] = 0;  // sky: transparent
  const glm::dvec3 light = mesh::LightVector(style.lightAzimuthDeg, style.lightAltitudeDeg);
  const int ss = depth.supersample;
  for (int y = 0; y < camera.height(); ++y)
    for (int x = 0; x < camera.width(); ++x) {
      float inv = depth.invDepth[depth.Index(x * ss + ss / 2, y * ss + ss / 2)];
      if (!(inv > 0)) continue;
      glm::dvec2 px(x + 0.5, y + 0.5);
      glm::dvec3 dir = camera.RayDirection(px);
      std::optional<RayHit> hit = RefineRayHit(surface, camera.RayOrigin(px), dir,
                                               1.0 / inv / glm::dot(dir, camera.forward()));
      if (!hit) continue;  // the surface's edge: no point to grade
      img.at(x, y)[1] = 255;
      terrain::SurfacePoint sp = surface.Evaluate(hit->uv.x, hit->uv.y);
      double t = HachureTone(sp.normal, light, style);
      if (t < params.minTone) continue;
      *img.at(x, y) = static_cast<uint8_t>(std::lround(255.0 * (1.0 - t)));
    }
  return img;
}

}  // namespace penrelief::lines
