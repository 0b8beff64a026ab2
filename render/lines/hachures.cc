#include "render/lines/hachures.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <span>

#include "core/parallel.h"
#include "core/timer.h"
#include "render/lines/fall_lines.h"
#include "render/lines/stroke_io.h"

namespace penrelief::lines {
namespace {

constexpr double kMinGapPen = 0.8;        // lines never nearer than this many line widths
constexpr double kMaxTurnCos = 0.7071;    // a line ends where one step turns more than 45 degrees
constexpr int kMaxStepsPerHalf = 200000;  // a fall line strictly descends; this only bounds work
// Each line's d_test / d_sep is its own, hachure_test_ratio +- kEndJitter
// (at most kEndRatioMax, below the seeds' 0.99), drawn from its number: lines
// that crowd alike (a converging slope) then end at uncorrelated places, not
// in rows across the slope (on a uniform converging slope the pair
// correlation of ends across it, lines::MeasureEndAlignment, goes from 1.85
// to 0.44; ends independent along the slope give 1).
constexpr double kEndJitter = 0.1, kEndRatioMax = 0.95;
// A line that ends where it crowds another and a line that starts a little
// further down the same slot (within kJoinTest of their d_test, heading at
// each other within kJoinCos) are one line with a gap: the gaps of a slot
// line up into a column of white dashes, so such lines are joined.
constexpr double kJoinTest = 1.5;
constexpr double kJoinCos = 0.866;  // 30 degrees

glm::dvec3 LightOf(const StyleParams& lit) {
  return mesh::LightVector(lit.lightAzimuthDeg, lit.lightAltitudeDeg);
}

// A uniform number in [0, 1) from an integer (splitmix64's finalizer).
double UnitHash(uint64_t k) {
  k += 0x9e3779b97f4a7c15ull;
  k = (k ^ (k >> 30)) * 0xbf58476d1ce4e5b9ull;
  k = (k ^ (k >> 27)) * 0x94d049bb133111ebull;
  k ^= k >> 31;
  return static_cast<double>(k >> 11) * 0x1.0p-53;
}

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

  void Clear() {
    for (std::vector<glm::vec2>& c : cells_) c.clear();
  }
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
  // The distance from q along unit `dir` to the nearest stored point within
  // `halfWidth` of that ray, beyond `from` and short of `reach` (HUGE_VAL when none).
  double Along(glm::dvec2 q, glm::dvec2 dir, double from, double reach, double halfWidth) const {
    int x0 = std::max(0, static_cast<int>((q.x - reach) / cell_));
    int x1 = std::min(nx_ - 1, static_cast<int>((q.x + reach) / cell_));
    int y0 = std::max(0, static_cast<int>((q.y - reach) / cell_));
    int y1 = std::min(ny_ - 1, static_cast<int>((q.y + reach) / cell_));
    double best = HUGE_VAL;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        for (const glm::vec2& p : cells_[static_cast<size_t>(y) * nx_ + x]) {
          const glm::dvec2 v = glm::dvec2(p) - q;
          const double along = glm::dot(v, dir);
          if (along <= from || along >= std::min(reach, best)) continue;
          if (std::abs(v.x * dir.y - v.y * dir.x) < halfWidth) best = along;
        }
    return best;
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
        light_(LightOf(LitFor(style, cam))),
        pageOrigin_(cam.PageFromScreen({0, 0})),
        grid_(cam.pageWidthMm(), cam.pageHeightMm(), 2.0 * prm.penWidthMm) {}

  // The visible surface point under a page position, with its tone.
  std::optional<Node> Lift(glm::dvec2 q) {
    std::optional<glm::dvec2> uv = HitUnder(q, true);
    return uv ? Check(*uv) : std::nullopt;
  }

  // The visible surface point under a page position with the target tone
  // (ToneImage's, before what other strokes leave and the minimum tone).
  std::optional<Node> TargetAt(glm::dvec2 q) {
    std::optional<glm::dvec2> uv = HitUnder(q, false);
    return uv ? Seen(*uv) : std::nullopt;
  }

  // The surface parameters of the ray through a page position where the
  // depth raster sees terrain (a seed tried, in the stats, when `seed`).
  std::optional<glm::dvec2> HitUnder(glm::dvec2 q, bool seed) {
    glm::dvec2 px = (q - pageOrigin_) / cam_.mmPerPx();
    double sx = px.x * depth_.supersample, sy = px.y * depth_.supersample;
    if (!(sx >= 0 && sy >= 0 && sx < depth_.width && sy < depth_.height)) return std::nullopt;
    float inv = depth_.invDepth[depth_.Index(static_cast<int>(sx), static_cast<int>(sy))];
    if (!(inv > 0)) return std::nullopt;
    if (seed) ++stats.seedsTried;
    glm::dvec3 dir = cam_.RayDirection(px);
    std::optional<RayHit> hit =
        RefineRayHit(s_, cam_.RayOrigin(px), dir, 1.0 / inv / glm::dot(dir, cam_.forward()));
    if (!hit) return std::nullopt;
    return hit->uv;
  }

  // The node at uv when it may be drawn: visible, facing the eye, on the
  // page, dark enough; nullopt otherwise. Not tested against other lines.
  std::optional<Node> Check(glm::dvec2 uv) const {
    std::optional<Node> n = Seen(uv);
    if (!n) return std::nullopt;
    if (others_) n->tone = ToneLeft(n->tone, others_->At(n->page));
    if (!(n->tone >= prm_.minTone)) return std::nullopt;
    return n;
  }

  // The node at uv with its target tone when the view sees it: visible,
  // facing the eye, on the page.
  std::optional<Node> Seen(glm::dvec2 uv) const {
    terrain::SurfacePoint sp = s_.Evaluate(uv.x, uv.y);
    terrain::ScreenPoint sc = cam_.Project(sp.p);
    if (!(sc.depth > cam_.nearM())) return std::nullopt;
    if (glm::dot(sp.normal, cam_.ToEye(sp.p)) <= 0.0) return std::nullopt;
    if (!mask_.VisibleAt(sc.px, 1.0 / sc.depth)) return std::nullopt;
    Node n{cam_.PageFromScreen(sc.px), sp.p, uv,
           CeiledTone(HachureTone(sp.normal, light_, style_), prm_)};
    if (!(n.page.x >= 0 && n.page.y >= 0 && n.page.x <= cam_.pageWidthMm() &&
          n.page.y <= cam_.pageHeightMm()))
      return std::nullopt;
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
      const ToneLayout l = LayoutForTone(n->tone, style_, prm_);
      if (grid_.Near(n->page, std::max(endScale_ * l.testMm, kMinGapPen * l.widthMm))) return;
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

  // Traces the whole fall line through a seed into line_, ending where it
  // crowds another at a d_test of its own; its page length.
  double Trace(const Node& seed) {
    up_.clear();
    down_.clear();
    // This line's d_test / d_sep: the scene's ratio +- kEndJitter, at most kEndRatioMax.
    const double ratio =
        std::min(prm_.testRatio + kEndJitter * (2.0 * UnitHash(traced_++) - 1.0), kEndRatioMax);
    endScale_ = ratio / prm_.testRatio;
    TraceHalf(seed, -1, up_);
    TraceHalf(seed, 1, down_);
    line_.assign(up_.rbegin(), up_.rend());
    line_.push_back(seed);
    line_.insert(line_.end(), down_.begin(), down_.end());
    return PageLength(line_);
  }

  // Appends line_ to the lines.
  void Keep() {
    nodes_.insert(nodes_.end(), line_.begin(), line_.end());
    lineStart_.push_back(nodes_.size());
    stats.lengthMm += PageLength(line_);
    ++stats.lines;
    AddToGrid(line_);
  }

  // Traces the whole fall line through a seed and appends it to the lines;
  // false when it is shorter than the minimum (then it is dropped).
  bool TraceLine(const Node& seed) {
    if (Trace(seed) < prm_.minLengthMm) {
      ++stats.dropped;
      return false;
    }
    Keep();
    return true;
  }

  static double PageLength(std::span<const Node> line) {
    double len = 0.0;
    for (size_t i = 1; i < line.size(); ++i) len += glm::distance(line[i - 1].page, line[i].page);
    return len;
  }

  // The grid keeps points along the line at most a quarter of the local
  // d_test apart (half a pen width where that is less), placed between the
  // integration points where steps are longer: a line then shows within 3%
  // of d_test, and queries scan few points.
  void AddToGrid(std::span<const Node> line) {
    grid_.Add(line[0].page);
    for (size_t i = 1; i < line.size(); ++i) {
      glm::dvec2 a = line[i - 1].page, b = line[i].page;
      double keep =
          std::max(0.5 * prm_.penWidthMm, 0.25 * LayoutForTone(line[i].tone, style_, prm_).testMm);
      int pieces = static_cast<int>(std::ceil(glm::distance(a, b) / keep));
      for (int k = 1; k <= pieces; ++k) grid_.Add(glm::mix(a, b, static_cast<double>(k) / pieces));
    }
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
    if (prm_.fitTone) FitTone();
    Emit(out);
  }

  // Turk and Banks's image-guided placement (G. Turk and D. Banks,
  // "Image-guided streamline placement", SIGGRAPH 1996) after Jobard and
  // Lefer's: the error is the page's ink blurred by a Gaussian of kToneBlurMm
  // (the hachures' and the other strokes') against the target tone blurred
  // alike over the terrain the view sees, squared and summed over cells of
  // kFitCellMm. Lines whose ink raises it are dropped, and new lines, traced
  // as Jobard and Lefer's are, laid where the page is too light when they
  // lower it. Whole lines only: trimming their ends to the tone lined the
  // ends up across a converging slope (MeasureEndAlignment 1.42 where
  // Jobard and Lefer's lines alone give 1.25).
  static constexpr double kFitCellMm = 0.5;
  // New lines are seeded at least this many d_sep from the lines (Jobard and Lefer's d_test).
  static constexpr double kInsertTest = 0.5;

  // Cells [x0, x0 + nx) x [y0, y0 + ny) of the fit's raster.
  struct Window {
    int x0 = 0, y0 = 0, nx = 0, ny = 0;
    std::vector<float> v;
  };

  // The 1D Gaussian of the fit, kToneBlurMm in cells, truncated at 3 sigma.
  std::vector<float> FitKernel() const {
    const double sigma = kToneBlurMm / kFitCellMm;
    const int r = static_cast<int>(std::ceil(3.0 * sigma));
    std::vector<float> k(static_cast<size_t>(2 * r + 1));
    double sum = 0.0;
    for (int i = -r; i <= r; ++i)
      sum += k[static_cast<size_t>(i + r)] =
          static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
    for (float& x : k) x = static_cast<float>(x / sum);
    return k;
  }

  // Convolves v (w x h, zero outside) with the kernel along rows and columns.
  // Only cells within the kernel's reach of a nonzero one are summed: the
  // others' sums are exactly 0, and a line's window is mostly such cells.
  void Convolve(std::vector<float>& v, int w, int h) const {
    const int r = static_cast<int>(kernel_.size() / 2);
    std::vector<float> tmp(v.size());
    // Per column, the rows whose row pass may be nonzero there.
    std::vector<int> lo(static_cast<size_t>(w), h), hi(static_cast<size_t>(w), -1);
    for (int y = 0; y < h; ++y) {
      const float* row = &v[static_cast<size_t>(y) * w];
      int first = 0, last = w - 1;
      while (first < w && row[first] == 0.0f) ++first;
      if (first == w) continue;
      while (row[last] == 0.0f) --last;
      for (int x = std::max(0, first - r); x <= std::min(w - 1, last + r); ++x) {
        float s = 0.0f;
        for (int i = std::max(-r, -x); i <= std::min(r, w - 1 - x); ++i)
          s += kernel_[static_cast<size_t>(i + r)] * row[x + i];
        tmp[static_cast<size_t>(y) * w + x] = s;
        lo[static_cast<size_t>(x)] = std::min(lo[static_cast<size_t>(x)], y);
        hi[static_cast<size_t>(x)] = y;
      }
    }
    std::fill(v.begin(), v.end(), 0.0f);
    for (int x = 0; x < w; ++x)
      for (int y = std::max(0, lo[static_cast<size_t>(x)] - r);
           y <= std::min(h - 1, hi[static_cast<size_t>(x)] + r); ++y) {
        float s = 0.0f;
        for (int i = std::max(-r, -y); i <= std::min(r, h - 1 - y); ++i)
          s += kernel_[static_cast<size_t>(i + r)] * tmp[static_cast<size_t>(y + i) * w + x];
        v[static_cast<size_t>(y) * w + x] = s;
      }
  }

  // The ink of a polyline spread bilinearly over the window's cells: a line's
  // width times its length per cell area.
  void Splat(std::span<const Node> line, Window& win) const {
    const double inv = 1.0 / kFitCellMm;
    auto add = [&](glm::dvec2 q, double mass) {
      const double fx = q.x * inv - 0.5 - win.x0, fy = q.y * inv - 0.5 - win.y0;
      const int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
      const double tx = fx - ix, ty = fy - iy;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int x = ix + dx, y = iy + dy;
          if (x < 0 || y < 0 || x >= win.nx || y >= win.ny) continue;
          win.v[static_cast<size_t>(y) * win.nx + x] +=
              static_cast<float>(mass * (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty));
        }
    };
    for (size_t i = 1; i < line.size(); ++i) {
      const glm::dvec2 a = line[i - 1].page, b = line[i].page;
      const double len = glm::distance(a, b);
      const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * kFitCellMm))));
      const double w = LayoutForTone(line[i - 1].tone, style_, prm_).widthMm;
      const double mass = w * len / n * inv * inv;
      for (int k = 0; k < n; ++k) add(glm::mix(a, b, (k + 0.5) / n), mass);
    }
  }

  // The blurred ink of a polyline over a window that holds all of it.
  Window BlurredInk(std::span<const Node> line) const {
    const int r = static_cast<int>(kernel_.size() / 2) + 2;
    glm::dvec2 lo(HUGE_VAL), hi(-HUGE_VAL);
    for (const Node& n : line) {
      lo = glm::min(lo, n.page);
      hi = glm::max(hi, n.page);
    }
    Window win;
    win.x0 = std::max(0, static_cast<int>(std::floor(lo.x / kFitCellMm)) - r);
    win.y0 = std::max(0, static_cast<int>(std::floor(lo.y / kFitCellMm)) - r);
    const int x1 = std::min(fitW_, static_cast<int>(std::ceil(hi.x / kFitCellMm)) + r);
    const int y1 = std::min(fitH_, static_cast<int>(std::ceil(hi.y / kFitCellMm)) + r);
    win.nx = std::max(0, x1 - win.x0);
    win.ny = std::max(0, y1 - win.y0);
    win.v.assign(static_cast<size_t>(win.nx) * win.ny, 0.0f);
    Splat(line, win);
    Convolve(win.v, win.nx, win.ny);
    return win;
  }

  // The change of the error when the polyline is added (sign 1) or removed (-1).
  double Delta(std::span<const Node> line, int sign, Window* keep = nullptr) const {
    Window win = BlurredInk(line);
    double d = 0.0;
    for (int y = 0; y < win.ny; ++y)
      for (int x = 0; x < win.nx; ++x) {
        const size_t g = static_cast<size_t>(y + win.y0) * fitW_ + x + win.x0;
        if (!seen_[g]) continue;
        const double b = win.v[static_cast<size_t>(y) * win.nx + x];
        d += b * (2.0 * sign * resid_[g] + b);
      }
    if (keep) *keep = std::move(win);
    return d;
  }

  void Apply(const Window& win, int sign) {
    for (int y = 0; y < win.ny; ++y)
      for (int x = 0; x < win.nx; ++x)
        resid_[static_cast<size_t>(y + win.y0) * fitW_ + x + win.x0] +=
            static_cast<float>(sign) * win.v[static_cast<size_t>(y) * win.nx + x];
  }

  // The residual over the terrain blurred again: the error's gradient per unit of ink laid at a
  // cell.
  void RefreshGradient() {
    grad_.assign(resid_.size(), 0.0f);
    for (size_t i = 0; i < resid_.size(); ++i) grad_[i] = seen_[i] ? resid_[i] : 0.0f;
    Convolve(grad_, fitW_, fitH_);
  }

  double GradAt(glm::dvec2 q) const {
    const int x = std::clamp(static_cast<int>(q.x / kFitCellMm), 0, fitW_ - 1);
    const int y = std::clamp(static_cast<int>(q.y / kFitCellMm), 0, fitH_ - 1);
    return grad_[static_cast<size_t>(y) * fitW_ + x];
  }

  void FitTone() {
    kernel_ = FitKernel();
    fitW_ = std::max(1, static_cast<int>(std::ceil(cam_.pageWidthMm() / kFitCellMm)));
    fitH_ = std::max(1, static_cast<int>(std::ceil(cam_.pageHeightMm() / kFitCellMm)));
    const size_t cells = static_cast<size_t>(fitW_) * fitH_;
    // The target: ToneImage's tone (0 below the minimum) where the view sees
    // a slope facing it; the other strokes' ink, already blurred
    // (PageCoverage), is part of the ink.
    std::vector<float> target(cells, 0.0f), weight(cells, 0.0f), others(cells, 0.0f);
    seen_.assign(cells, 0);
    // Each cell on its own, in bands of rows on the stage's threads (TargetAt counts nothing).
    ForEachChunk(static_cast<size_t>(fitH_), StageThreads(), [&](size_t, size_t y0, size_t y1) {
      for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y)
        for (int x = 0; x < fitW_; ++x) {
          const glm::dvec2 q((x + 0.5) * kFitCellMm, (y + 0.5) * kFitCellMm);
          std::optional<Node> n = TargetAt(q);
          if (!n) continue;
          const size_t i = static_cast<size_t>(y) * fitW_ + x;
          seen_[i] = 1;
          weight[i] = 1.0f;
          if (n->tone >= prm_.minTone) target[i] = static_cast<float>(n->tone);
          if (others_) others[i] = static_cast<float>(others_->At(q));
        }
    });
    Convolve(target, fitW_, fitH_);
    Convolve(weight, fitW_, fitH_);
    Window all;
    all.nx = fitW_;
    all.ny = fitH_;
    all.v = std::move(others);
    for (size_t k = 0; k + 1 < lineStart_.size(); ++k) Splat(Line(k), all);
    Convolve(all.v, fitW_, fitH_);
    resid_.resize(cells);
    for (size_t i = 0; i < cells; ++i)
      resid_[i] = all.v[i] - (weight[i] > 1e-6f ? target[i] / weight[i] : 0.0f);
    dropped_.assign(lineStart_.size() - 1, 0);
    // Two rounds: a third changes the demo's error by under 0.1%.
    for (int round = 0; round < 2; ++round) {
      DropLines();
      RefreshGradient();
      AddLines();
    }
    DropLines();
    Compact();
  }

  std::span<const Node> Line(size_t k) const {
    return std::span<const Node>(nodes_.data() + lineStart_[k], lineStart_[k + 1] - lineStart_[k]);
  }

  // Lines whose ink raises the error are dropped.
  void DropLines() {
    for (size_t k = 0; k < dropped_.size(); ++k) {
      if (dropped_[k]) continue;
      Window w;
      if (!(Delta(Line(k), -1, &w) < 0.0)) continue;
      Apply(w, -1);
      dropped_[k] = 1;
    }
  }

  // A new line through page point q, kept when it lowers the error: a
  // Jobard and Lefer line (TraceLine's d_test), seeded kInsertTest d_sep clear of the lines.
  void TryAdd(glm::dvec2 q, double sep) {
    if (GradAt(q) >= 0.0 || grid_.Near(q, 0.99 * kInsertTest * sep)) return;
    std::optional<Node> seed = Lift(q);
    if (!seed || Trace(*seed) < prm_.minLengthMm) return;
    Window w;
    if (!(Delta(line_, 1, &w) < 0.0)) return;
    Apply(w, 1);
    Keep();
    dropped_.push_back(0);
  }

  // New lines in the gaps between lines, seeded at a gap's middle (or d_sep
  // beside a line with none near), then at cells a millimetre apart where
  // the page is too light, lightest first.
  void AddLines() {
    grid_.Clear();
    for (size_t k = 0; k < dropped_.size(); ++k)
      if (!dropped_[k]) AddToGrid(Line(k));
    const size_t lines = dropped_.size();
    for (size_t k = 0; k < lines; ++k) {
      if (dropped_[k]) continue;
      const size_t a = lineStart_[k], b = lineStart_[k + 1];
      double since = HUGE_VAL;
      for (size_t i = a; i < b; ++i) {
        const Node p = nodes_[i];
        const double sep = LayoutForTone(p.tone, style_, prm_).sepMm;
        if (i > a) since += glm::distance(nodes_[i - 1].page, p.page);
        if (since < sep) continue;
        since = 0.0;
        const glm::dvec2 t = nodes_[std::min(i + 1, b - 1)].page - nodes_[i > a ? i - 1 : a].page;
        const double tl = glm::length(t);
        if (!(tl > 0)) continue;
        const glm::dvec2 normal(-t.y / tl, t.x / tl);
        for (int side : {1, -1}) {
          const glm::dvec2 dir = static_cast<double>(side) * normal;
          const double gap = grid_.Along(p.page, dir, 0.3 * sep, 3.0 * sep, 0.3 * sep);
          const double d = gap < 3.0 * sep ? 0.5 * gap : sep;
          if (d >= kInsertTest * sep) TryAdd(p.page + d * dir, sep);
        }
      }
    }
    struct Cell {
      float grad;
      int x, y;
    };
    std::vector<Cell> light;
    for (int y = 0; y < fitH_; y += 2)
      for (int x = 0; x < fitW_; x += 2) {
        const size_t i = static_cast<size_t>(y) * fitW_ + x;
        if (seen_[i] && grad_[i] < 0.0f) light.push_back({grad_[i], x, y});
      }
    std::sort(light.begin(), light.end(), [](const Cell& a, const Cell& b) {
      return a.grad != b.grad ? a.grad < b.grad : a.y != b.y ? a.y < b.y : a.x < b.x;
    });
    const double closest = kInsertTest * LayoutForTone(1.0, style_, prm_).sepMm;
    for (const Cell& c : light) {
      const glm::dvec2 q((c.x + 0.5) * kFitCellMm, (c.y + 0.5) * kFitCellMm);
      if (grid_.Near(q, 0.99 * closest)) continue;  // no seed this near a line at any tone
      if (std::optional<Node> n = Lift(q)) TryAdd(q, LayoutForTone(n->tone, style_, prm_).sepMm);
    }
  }

  // The lines kept, one after another again; the stats counted anew.
  void Compact() {
    std::vector<Node> nodes;
    std::vector<size_t> starts = {0};
    stats.lines = 0;
    stats.lengthMm = 0.0;
    for (size_t k = 0; k < dropped_.size(); ++k) {
      if (dropped_[k]) continue;
      std::span<const Node> line = Line(k);
      nodes.insert(nodes.end(), line.begin(), line.end());
      starts.push_back(nodes.size());
      ++stats.lines;
      stats.lengthMm += PageLength(line);
    }
    nodes_ = std::move(nodes);
    lineStart_ = std::move(starts);
  }

  static constexpr size_t kNone = SIZE_MAX;

  // For each line the line it joins on to at its downhill end (kNone when
  // none): a line that ends crowding another, joined to the line that starts
  // just below it in the same slot. Nearest pairs first, each end once.
  std::vector<size_t> Joins() const {
    const size_t n = lineStart_.size() - 1;
    std::vector<size_t> next(n, kNone);
    const double cell = 2.0 * prm_.penWidthMm;
    const int nx = std::max(1, static_cast<int>(std::ceil(cam_.pageWidthMm() / cell)));
    const int ny = std::max(1, static_cast<int>(std::ceil(cam_.pageHeightMm() / cell)));
    std::vector<std::vector<size_t>> starts(static_cast<size_t>(nx) * ny);
    auto cellOf = [&](glm::dvec2 p, int& x, int& y) {
      x = std::clamp(static_cast<int>(p.x / cell), 0, nx - 1);
      y = std::clamp(static_cast<int>(p.y / cell), 0, ny - 1);
    };
    for (size_t k = 0; k < n; ++k) {
      int x, y;
      cellOf(nodes_[lineStart_[k]].page, x, y);
      starts[static_cast<size_t>(y) * nx + x].push_back(k);
    }
    struct Pair {
      double d;
      size_t from, to;
    };
    std::vector<Pair> pairs;
    for (size_t k = 0; k < n; ++k) {
      const size_t a = lineStart_[k], b = lineStart_[k + 1];
      if (b - a < 2) continue;
      const Node& e = nodes_[b - 1];
      const glm::dvec2 out = glm::normalize(e.page - nodes_[b - 2].page);
      const ToneLayout l = LayoutForTone(e.tone, style_, prm_);
      const double reach = kJoinTest * l.testMm;
      int x0, y0, x1, y1;
      cellOf(e.page - glm::dvec2(reach), x0, y0);
      cellOf(e.page + glm::dvec2(reach), x1, y1);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          for (size_t j : starts[static_cast<size_t>(y) * nx + x]) {
            const size_t ja = lineStart_[j];
            if (j == k || lineStart_[j + 1] - ja < 2) continue;
            const glm::dvec2 d = nodes_[ja].page - e.page;
            const double len = glm::length(d);
            const glm::dvec2 in = glm::normalize(nodes_[ja + 1].page - nodes_[ja].page);
            if (!(len > 0) || len > reach || glm::dot(out, d) < kJoinCos * len ||
                glm::dot(in, d) < kJoinCos * len)
              continue;
            pairs.push_back({len, k, j});
          }
    }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& p, const Pair& q) {
      return p.d != q.d ? p.d < q.d : p.from != q.from ? p.from < q.from : p.to < q.to;
    });
    std::vector<uint8_t> hasPrev(n, 0);
    std::vector<size_t> head(n);  // the first line of each line's chain
    for (size_t k = 0; k < n; ++k) head[k] = k;
    auto headOf = [&](size_t k) {
      while (head[k] != k) k = head[k] = head[head[k]];
      return k;
    };
    for (const Pair& p : pairs) {
      if (next[p.from] != kNone || hasPrev[p.to] || headOf(p.from) == headOf(p.to)) continue;
      next[p.from] = p.to;
      hasPrev[p.to] = 1;
      head[headOf(p.to)] = headOf(p.from);
    }
    return next;
  }

  // Strokes of one width per vertex, from the tone at each, into a StrokeSet.
  struct StrokeWriter {
    const Tracer& t;
    StrokeSet& out;
    std::vector<glm::dvec3> pts;
    std::vector<glm::dvec2> page;
    std::vector<float> ws;
    void Push(const glm::dvec3& w, glm::dvec2 p, double tone) {
      pts.push_back(w);
      page.push_back(p);
      ws.push_back(
          static_cast<float>(LayoutForTone(tone, t.style_, t.prm_).widthMm / terrain::kMmPerPt));
    }
    void Flush() {
      if (pts.size() >= 2) {
        ws.back() = ws[ws.size() - 2];
        out.Add(StrokeClass::FormLine, pts, ws, page);
      }
      pts.clear();
      page.clear();
      ws.clear();
    }
  };

  void Emit(StrokeSet& out) const {
    const std::vector<size_t> next = Joins();
    std::vector<uint8_t> joined(next.size(), 0);
    for (size_t k : next)
      if (k != kNone) joined[k] = 1;
    StrokeWriter w{*this, out, {}, {}, {}};
    std::vector<Node> L;
    size_t li = 0;
    for (size_t first = 0; first < next.size(); ++first) {
      if (joined[first]) continue;
      L.clear();
      for (size_t k = first; k != kNone; k = next[k])
        L.insert(L.end(), nodes_.begin() + static_cast<std::ptrdiff_t>(lineStart_[k]),
                 nodes_.begin() + static_cast<std::ptrdiff_t>(lineStart_[k + 1]));
      if (prm_.strokeLengthMm > 0.0) {
        EmitDashes(L, li++, w);
        continue;
      }
      for (const Node& n : L) w.Push(n.world, n.page, n.tone);
      w.Flush();
    }
  }

  // Davis's short strokes along line L (the li-th), at a phase of its own: a
  // golden-ratio step by line number set neighbours' ends in a lattice.
  void EmitDashes(const std::vector<Node>& L, size_t li, StrokeWriter& w) const {
    const double dash = prm_.strokeLengthMm, gap = 0.5 * dash, period = dash + gap;
    double s = UnitHash(li ^ 0x5851f42d4c957f2dull) * period;  // position in the period at L[0]
    bool inDash = s < dash;
    if (inDash) w.Push(L[0].world, L[0].page, L[0].tone);
    for (size_t i = 1; i < L.size(); ++i) {
      double seg = glm::distance(L[i - 1].page, L[i].page);
      double done = 0.0;
      while (true) {
        double toEdge = (inDash ? dash : period) - s;
        if (toEdge > seg - done) break;
        done += toEdge;
        double f = seg > 0 ? done / seg : 0.0;
        w.Push(glm::mix(L[i - 1].world, L[i].world, f), glm::mix(L[i - 1].page, L[i].page, f),
               glm::mix(L[i - 1].tone, L[i].tone, f));
        if (inDash) w.Flush();
        s = inDash ? dash : 0.0;
        inDash = !inDash;
      }
      s += seg - done;
      if (inDash) w.Push(L[i].world, L[i].page, L[i].tone);
    }
    w.Flush();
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
  std::vector<Node> up_, down_, line_;   // scratch of Trace
  uint64_t traced_ = 0;                  // lines traced so far, kept or dropped
  double endScale_ = 1.0;                // the line being traced: its d_test over the scene's
  std::vector<Node> nodes_;              // every kept line, one after another
  std::vector<size_t> lineStart_ = {0};  // line k is nodes_[lineStart_[k], lineStart_[k + 1])
  // The tone fit: which lines it dropped; its raster, cells of kFitCellMm.
  std::vector<uint8_t> dropped_;
  std::vector<float> kernel_, resid_, grad_;
  std::vector<uint8_t> seen_;
  int fitW_ = 0, fitH_ = 0;
};

}  // namespace

double HachureTone(const glm::dvec3& n, const glm::dvec3& light, const StyleParams& style) {
  return std::clamp(FormLineWidth(n, light, style) / style.maxWidthPt, 0.0, 1.0);
}

double CeiledTone(double tone, const HachureParams& prm) {
  if (!(tone > prm.minTone) || !(prm.minTone < 1.0)) return tone;
  return prm.minTone + (tone - prm.minTone) * (prm.maxTone - prm.minTone) / (1.0 - prm.minTone);
}

ToneLayout LayoutForTone(double tone, const StyleParams& style, const HachureParams& prm) {
  const double pen = prm.penWidthMm;
  const double widest = std::max(style.maxWidthPt * terrain::kMmPerPt, pen);
  const double lo = std::max(prm.minTone, 1e-3);
  // The ink evenly spaced lines lay down never passes the ceiling: where the
  // lines stand parallel (a uniform steep face) they are `density` denser
  // than the tone asks, and at max_tone 0.5 they still leave a pen width of
  // paper between them.
  const double t = std::clamp(tone * prm.density, lo, std::max(lo, prm.maxTone));
  ToneLayout l;
  switch (prm.tone) {
    case ToneMode::Spacing:
      l.widthMm = pen;
      l.sepMm = pen / t;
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
  const int r = std::max(1, static_cast<int>(std::lround(0.5 * kToneBlurMm * pxPerMm)));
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
  const glm::dvec3 light = LightOf(LitFor(style, camera));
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
      terrain::SurfacePoint sp = surface.Evaluate(hit->uv.x, hit->uv.y);
      // The sheet's underside, seen past the model's edge: no slope to grade.
      if (!(glm::dot(sp.normal, camera.ToEye(sp.p)) > 0.0)) continue;
      img.at(x, y)[1] = 255;
      double t = HachureTone(sp.normal, light, style);
      if (t < params.minTone) continue;
      if (params.method == DrawMethod::Hachures) t = CeiledTone(t, params);
      *img.at(x, y) = static_cast<uint8_t>(std::lround(255.0 * (1.0 - t)));
    }
  return img;
}

}  // namespace penrelief::lines
