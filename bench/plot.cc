// Line-chart plotter for benchmark results: axis ranges and ticks, layout,
// anti-aliased strokes and markers through a coverage mask, and text drawn
// with the embedded 5x7 font. Everything is plain arithmetic on the pixels, so
// the same input gives the same image.
#include "bench/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "bench/font5x7.h"

namespace penrelief::bench {
namespace {

struct Rgb {
  uint8_t r, g, b;
};

constexpr Rgb kPaper{255, 255, 255};
constexpr Rgb kInk{25, 25, 25};
constexpr Rgb kFrame{70, 70, 70};
constexpr Rgb kGrid{226, 226, 226};
constexpr Rgb kMinorGrid{243, 243, 243};
constexpr Rgb kLegendBorder{170, 170, 170};
constexpr Rgb kPalette[] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
                            {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127},
                            {188, 189, 34},  {23, 190, 207}};
constexpr int kPaletteSize = static_cast<int>(sizeof kPalette / sizeof kPalette[0]);
constexpr int kShapeCount = 4;  // circle, square, diamond, triangle

constexpr int kTextScale = 2;  // font pixels per glyph dot
constexpr int kMargin = 14;    // image edge to the outermost text
constexpr int kGap = 8;        // between blocks of text
constexpr int kTickLength = 6;
constexpr int kMinWidth = 320, kMinHeight = 200;
constexpr double kLineWidth = 2.5;
constexpr double kMarkerRadius = 4.5;
constexpr double kRangePad = 0.04;  // fraction of the data span added on each side
constexpr int kMaxTicks = 60;
constexpr double kMaxValue = 1e300;  // axis range limit that keeps spans finite

// Half-open pixel rectangle: [left, right) x [top, bottom).
struct Rect {
  int left, top, right, bottom;
};

// Continuous pixel coordinates; pixel (x, y) covers [x, x + 1) x [y, y + 1).
struct Point {
  double x, y;
};

// ---- Pixels and text ----

void Blend(Image& image, int x, int y, Rgb c, double alpha) {
  if (x < 0 || y < 0 || x >= image.width || y >= image.height || !(alpha > 0)) return;
  alpha = std::min(alpha, 1.0);
  uint8_t* p = image.at(x, y);
  const int target[3] = {c.r, c.g, c.b};
  for (int i = 0; i < 3; ++i)
    p[i] = static_cast<uint8_t>(std::lround(p[i] + (target[i] - p[i]) * alpha));
}

void FillRect(Image& image, Rect r, Rgb c) {
  for (int y = r.top; y < r.bottom; ++y)
    for (int x = r.left; x < r.right; ++x) Blend(image, x, y, c, 1.0);
}

// One-pixel outline just inside `r`.
void StrokeRect(Image& image, Rect r, Rgb c) {
  FillRect(image, {r.left, r.top, r.right, r.top + 1}, c);
  FillRect(image, {r.left, r.bottom - 1, r.right, r.bottom}, c);
  FillRect(image, {r.left, r.top, r.left + 1, r.bottom}, c);
  FillRect(image, {r.right - 1, r.top, r.right, r.bottom}, c);
}

int TextWidth(std::string_view text, int scale) {
  if (text.empty()) return 0;
  return static_cast<int>(text.size()) * (kGlyphWidth + 1) * scale - scale;
}

// Cap height: what labels are centred on.
int CapHeight(int scale) {
  return kGlyphHeight * scale;
}

// Full line height, descenders included: what the layout reserves.
int TextHeight(int scale) {
  return (kGlyphHeight + kGlyphDescent) * scale;
}

// The largest scale (kTextScale or 1) at which `text` fits in `maxWidth`.
int FitScale(std::string_view text, int maxWidth) {
  return TextWidth(text, kTextScale) <= maxWidth ? kTextScale : 1;
}

// `text`, cut and ended with ".." where it is wider than `maxWidth` at `scale`.
std::string FitText(std::string_view text, int maxWidth, int scale) {
  if (TextWidth(text, scale) <= maxWidth) return std::string(text);
  int keep = std::max(0, (maxWidth + scale) / ((kGlyphWidth + 1) * scale) - 2);
  return std::string(text.substr(0, static_cast<size_t>(keep))) + "..";
}

void DrawGlyph(Image& image, int left, int top, char ch, Rgb c, int scale) {
  const uint8_t* rows = Glyph5x7(ch);
  top += GlyphDrop(ch) * scale;
  for (int row = 0; row < kGlyphHeight; ++row)
    for (int col = 0; col < kGlyphWidth; ++col)
      if ((rows[row] >> (kGlyphWidth - 1 - col)) & 1)
        FillRect(image,
                 {left + col * scale, top + row * scale, left + (col + 1) * scale,
                  top + (row + 1) * scale},
                 c);
}

enum class Align { kLeft, kCenter, kRight };

int AlignedLeft(int anchorX, int width, Align align) {
  if (align == Align::kCenter) return anchorX - width / 2;
  if (align == Align::kRight) return anchorX - width;
  return anchorX;
}

void DrawText(Image& image, int anchorX, int top, std::string_view text, Rgb c, int scale,
              Align align) {
  int left = AlignedLeft(anchorX, TextWidth(text, scale), align);
  for (char ch : text) {
    DrawGlyph(image, left, top, ch, c, scale);
    left += (kGlyphWidth + 1) * scale;
  }
}

// ---- Anti-aliased shapes ----

// Per-pixel coverage in [0, 1] over a clip rectangle; shapes raise it, and
// Paint blends one colour through it, so overlapping strokes of one series do
// not darken their joints.
class Coverage {
 public:
  explicit Coverage(Rect clip)
      : clip_(clip),
        alpha_(static_cast<size_t>(std::max(0, clip.right - clip.left)) *
                   static_cast<size_t>(std::max(0, clip.bottom - clip.top)),
               0.0) {}

  void Raise(int x, int y, double a) {
    if (x < clip_.left || y < clip_.top || x >= clip_.right || y >= clip_.bottom) return;
    double& v = alpha_[Index(x, y)];
    v = std::max(v, std::clamp(a, 0.0, 1.0));
  }

  const Rect& clip() const { return clip_; }

  void Paint(Image& image, Rgb c) const {
    for (int y = clip_.top; y < clip_.bottom; ++y)
      for (int x = clip_.left; x < clip_.right; ++x) Blend(image, x, y, c, alpha_[Index(x, y)]);
  }

 private:
  size_t Index(int x, int y) const {
    return static_cast<size_t>(y - clip_.top) * static_cast<size_t>(clip_.right - clip_.left) +
           static_cast<size_t>(x - clip_.left);
  }

  Rect clip_;
  std::vector<double> alpha_;
};

double DistanceToSegment(Point p, Point a, Point b) {
  double dx = b.x - a.x, dy = b.y - a.y;
  double lengthSq = dx * dx + dy * dy;
  double t = lengthSq > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / lengthSq : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

// Calls visit(x, y, centre) for every pixel of `clip` whose box meets [lo, hi]
// grown by `reach`.
template <typename Visit>
void ForPixelsNear(Rect clip, Point lo, Point hi, double reach, Visit visit) {
  for (double v : {lo.x, lo.y, hi.x, hi.y})
    if (!std::isfinite(v)) return;
  auto bound = [](double v, int least, int most) {
    return static_cast<int>(std::clamp(v, static_cast<double>(least), static_cast<double>(most)));
  };
  int x0 = bound(std::floor(lo.x - reach), clip.left, clip.right);
  int x1 = bound(std::ceil(hi.x + reach), clip.left - 1, clip.right - 1);
  int y0 = bound(std::floor(lo.y - reach), clip.top, clip.bottom);
  int y1 = bound(std::ceil(hi.y + reach), clip.top - 1, clip.bottom - 1);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) visit(x, y, Point{x + 0.5, y + 0.5});
}

void StrokeSegment(Coverage& coverage, Point a, Point b, double width) {
  Point lo{std::min(a.x, b.x), std::min(a.y, b.y)}, hi{std::max(a.x, b.x), std::max(a.y, b.y)};
  ForPixelsNear(coverage.clip(), lo, hi, width / 2 + 1, [&](int x, int y, Point centre) {
    coverage.Raise(x, y, width / 2 + 0.5 - DistanceToSegment(centre, a, b));
  });
}

// Signed distance (negative inside) from offset (dx, dy) to a marker of size `r`.
double MarkerDistance(int shape, double dx, double dy, double r) {
  double ax = std::abs(dx), ay = std::abs(dy);
  switch (shape % kShapeCount) {
    case 0:
      return std::hypot(dx, dy) - r;
    case 1:
      return std::max(ax, ay) - 0.85 * r;
    case 2:
      return (ax + ay - 1.3 * r) / std::sqrt(2.0);
    default: {
      double half = 0.65 * r;  // centroid to edge of an upward triangle
      return std::max({dy - half, 0.866 * ax - 0.5 * dy - half});
    }
  }
}

void StampMarker(Coverage& coverage, Point c, int shape, double r) {
  ForPixelsNear(coverage.clip(), c, c, 1.4 * r + 1, [&](int x, int y, Point centre) {
    coverage.Raise(x, y, 0.5 - MarkerDistance(shape, centre.x - c.x, centre.y - c.y, r));
  });
}

// ---- Axes ----

struct Tick {
  double pos;         // axis units: the value, or its log10 on a log axis
  std::string label;  // empty for a minor tick
};

struct Axis {
  bool log = false;
  double lo = 0, hi = 1;  // axis units
  std::vector<Tick> ticks;
};

bool Plottable(double v, bool log) {
  return std::isfinite(v) && (!log || v > 0);
}

double ToAxisUnits(double v, bool log) {
  return log ? std::log10(v) : v;
}

std::string Printf(const char* format, int precision, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, precision, v);
  return buf;
}

// "1.5e6" style: no '+', no exponent padding, no trailing mantissa zeros.
std::string FormatScientific(double v, int precision) {
  std::string s = Printf("%.*e", precision, v);
  size_t e = s.find('e');
  std::string mantissa = s.substr(0, e);
  if (mantissa.find('.') != std::string::npos) {
    mantissa.erase(mantissa.find_last_not_of('0') + 1);
    if (mantissa.back() == '.') mantissa.pop_back();
  }
  return mantissa + "e" + std::to_string(std::atoi(s.c_str() + e + 1));
}

int Exponent10(double v) {
  return static_cast<int>(std::floor(std::log10(std::abs(v)) + 1e-9));
}

// Label for the linear tick `v` on an axis whose ticks are `step` apart.
std::string LinearLabel(double v, double step, double maxAbs) {
  if (v == 0) return "0";
  int stepExponent = Exponent10(step);
  if (stepExponent < -4 || maxAbs >= 1e6)
    return FormatScientific(v, std::max(0, Exponent10(v) - stepExponent));
  return Printf("%.*f", std::max(0, -stepExponent), v);
}

// The 1, 2 or 5 times a power of ten nearest to `raw`.
double NiceStep(double raw) {
  double power = std::pow(10.0, std::floor(std::log10(raw)));
  double f = raw / power;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * power;
}

std::vector<Tick> LinearTicks(double lo, double hi) {
  double step = NiceStep((hi - lo) / 5);
  if (!(step > 0) || !std::isfinite(step)) return {};
  double first = std::ceil(lo / step - 1e-9);
  double count = std::floor(hi / step + 1e-9) - first + 1;
  double maxAbs = std::max(std::abs(lo), std::abs(hi));
  std::vector<Tick> ticks;
  for (int i = 0; i < static_cast<int>(std::clamp(count, 0.0, 1.0 * kMaxTicks)); ++i) {
    double v = (first + i) * step;
    if (std::abs(v) < step * 1e-6) v = 0;
    ticks.push_back({v, LinearLabel(v, step, maxAbs)});
  }
  return ticks;
}

// Label for the log tick at mantissa * 10^decade.
std::string LogLabel(int mantissa, int decade) {
  if (decade >= -4 && decade <= 5)
    return Printf("%.*f", std::max(0, -decade), mantissa * std::pow(10.0, decade));
  return std::to_string(mantissa) + "e" + std::to_string(decade);
}

// The smallest 1-2-5 step of decades that labels at most 8 of `decades`.
int DecadeStride(int decades) {
  for (int power = 1;; power *= 10)
    for (int m : {1, 2, 5})
      if (m * power * 8 >= decades) return m * power;
}

// Log ticks at mantissa * 10^d within [lo, hi]; mantissas whose bit is set in
// `labeled` get a label (decade labels thinned to at most 8); unlabeled decades
// and, over at most 6 decades, the rest of 1..9 are minor ticks.
std::vector<Tick> LogTicksWith(double lo, double hi, unsigned labeled) {
  int firstDecade = static_cast<int>(std::floor(lo)), lastDecade = static_cast<int>(std::floor(hi));
  int decades = lastDecade - firstDecade + 1;
  int stride = DecadeStride(decades);
  std::vector<Tick> ticks;
  for (int d = firstDecade; d <= lastDecade; ++d) {
    for (int m = 1; m <= 9; ++m) {
      double pos = d + std::log10(m);
      if (pos < lo - 1e-9 || pos > hi + 1e-9) continue;
      bool isLabeled = ((labeled >> m) & 1) && (m != 1 || ((d % stride) + stride) % stride == 0);
      if (isLabeled)
        ticks.push_back({pos, LogLabel(m, d)});
      else if ((m == 1 && decades <= 40) || decades <= 6)
        ticks.push_back({pos, ""});
    }
  }
  return ticks;
}

int CountLabeled(const std::vector<Tick>& ticks) {
  return static_cast<int>(
      std::count_if(ticks.begin(), ticks.end(), [](const Tick& t) { return !t.label.empty(); }));
}

// Linear 1-2-5 ticks in value space, placed on a log axis spanning [lo, hi].
std::vector<Tick> LinearTicksOnLog(double lo, double hi) {
  std::vector<Tick> ticks;
  for (Tick& t : LinearTicks(std::pow(10.0, lo), std::pow(10.0, hi)))
    if (t.pos > 0) ticks.push_back({std::log10(t.pos), std::move(t.label)});
  return ticks;
}

// Decade ticks, or 1-2-5 or 1..9 ticks when that gives fewer than three labels;
// on a range too narrow for two of those, linear ticks in value space.
void SetLogTicks(Axis& axis) {
  constexpr unsigned kMantissaSets[] = {1u << 1, (1u << 1) | (1u << 2) | (1u << 5), 0x3FEu};
  for (unsigned labeled : kMantissaSets) {
    axis.ticks = LogTicksWith(axis.lo, axis.hi, labeled);
    if (CountLabeled(axis.ticks) >= 3) return;
  }
  if (CountLabeled(axis.ticks) < 2) axis.ticks = LinearTicksOnLog(axis.lo, axis.hi);
}

// Data range in axis units, padded; an empty or single-valued range gets a default width.
std::pair<double, double> PaddedRange(const std::vector<double>& values, bool log) {
  if (values.empty()) return {0.0, 1.0};
  auto [minIt, maxIt] = std::minmax_element(values.begin(), values.end());
  double lo = std::clamp(*minIt, -kMaxValue, kMaxValue);
  double hi = std::clamp(*maxIt, -kMaxValue, kMaxValue);
  double pad = (hi - lo) * kRangePad;
  if (!(pad > std::abs(lo) * 1e-12)) pad = log ? 0.5 : (lo == 0 ? 1.0 : std::abs(lo) * 0.1);
  return {lo - pad, hi + pad};
}

Axis BuildAxis(const std::vector<double>& values, bool log) {
  Axis axis;
  axis.log = log;
  std::tie(axis.lo, axis.hi) = PaddedRange(values, log);
  if (log)
    SetLogTicks(axis);
  else
    axis.ticks = LinearTicks(axis.lo, axis.hi);
  return axis;
}

int PointCount(const Series& s) {
  return static_cast<int>(std::min(s.x.size(), s.y.size()));
}

bool PointPlottable(const Series& s, int i, const ChartSpec& spec) {
  return Plottable(s.x[i], spec.logX) && Plottable(s.y[i], spec.logY);
}

// Axis-unit coordinates of all plottable points, for the axis ranges.
void CollectValues(const ChartSpec& spec, const std::vector<Series>& series,
                   std::vector<double>& xs, std::vector<double>& ys) {
  for (const Series& s : series) {
    for (int i = 0; i < PointCount(s); ++i) {
      if (!PointPlottable(s, i, spec)) continue;
      xs.push_back(ToAxisUnits(s.x[i], spec.logX));
      ys.push_back(ToAxisUnits(s.y[i], spec.logY));
    }
  }
}

// ---- Layout and mapping ----

struct Layout {
  Rect plot;
  int titleTop = kMargin, yLabelTop = kMargin, xTickTop = 0, xLabelTop = 0;
};

int MaxLabelWidth(const std::vector<Tick>& ticks) {
  int width = 0;
  for (const Tick& t : ticks) width = std::max(width, TextWidth(t.label, kTextScale));
  return width;
}

int LastLabelWidth(const std::vector<Tick>& ticks) {
  for (auto it = ticks.rbegin(); it != ticks.rend(); ++it)
    if (!it->label.empty()) return TextWidth(it->label, kTextScale);
  return 0;
}

Layout ComputeLayout(const ChartSpec& spec, int width, int height, const Axis& x, const Axis& y) {
  Layout layout;
  int textHeight = TextHeight(kTextScale);
  int cursor = kMargin;
  if (!spec.title.empty()) cursor += textHeight + kGap + kGap / 2;
  layout.yLabelTop = cursor;
  if (!spec.yLabel.empty()) cursor += textHeight + kGap;
  int top = cursor + CapHeight(kTextScale) / 2 + kGap / 2;
  int left = kMargin + MaxLabelWidth(y.ticks) + kGap + kTickLength;
  int right = width - std::max(kMargin + 6, LastLabelWidth(x.ticks) / 2 + 6);
  int bottom = height - kMargin - textHeight - kTickLength - kGap / 2 -
               (spec.xLabel.empty() ? 0 : textHeight + kGap);
  layout.plot = {left, top, std::max(right, left + 1), std::max(bottom, top + 1)};
  layout.xTickTop = layout.plot.bottom + kTickLength + kGap / 2;
  layout.xLabelTop = layout.xTickTop + textHeight + kGap;
  return layout;
}

// Maps axis units to continuous pixel coordinates inside the plot rectangle.
struct Mapper {
  const Axis& x;
  const Axis& y;
  Rect plot;

  double PixelX(double pos) const {
    return plot.left + (pos - x.lo) / (x.hi - x.lo) * (plot.right - plot.left);
  }
  double PixelY(double pos) const {
    return plot.bottom - (pos - y.lo) / (y.hi - y.lo) * (plot.bottom - plot.top);
  }
  Point ToPixel(double xv, double yv) const {
    return {PixelX(ToAxisUnits(xv, x.log)), PixelY(ToAxisUnits(yv, y.log))};
  }
};

// ---- Chart parts ----

void DrawGrid(Image& image, const Mapper& m) {
  const Rect& p = m.plot;
  for (const Tick& t : m.x.ticks) {
    int px = static_cast<int>(std::floor(m.PixelX(t.pos)));
    FillRect(image, {px, p.top, px + 1, p.bottom}, t.label.empty() ? kMinorGrid : kGrid);
  }
  for (const Tick& t : m.y.ticks) {
    int py = static_cast<int>(std::floor(m.PixelY(t.pos)));
    FillRect(image, {p.left, py, p.right, py + 1}, t.label.empty() ? kMinorGrid : kGrid);
  }
}

// Tick marks outside the frame, and labels that do not overlap the previous one.
void DrawXTicks(Image& image, const Mapper& m, int labelTop) {
  int lastRight = -1 << 20;
  for (const Tick& t : m.x.ticks) {
    int px = static_cast<int>(std::floor(m.PixelX(t.pos)));
    int length = t.label.empty() ? kTickLength / 2 : kTickLength;
    FillRect(image, {px, m.plot.bottom, px + 1, m.plot.bottom + length}, kFrame);
    int labelWidth = TextWidth(t.label, kTextScale);
    if (t.label.empty() || px - labelWidth / 2 < lastRight + kGap) continue;
    DrawText(image, px, labelTop, t.label, kInk, kTextScale, Align::kCenter);
    lastRight = px - labelWidth / 2 + labelWidth;
  }
}

void DrawYTicks(Image& image, const Mapper& m) {
  int textHeight = TextHeight(kTextScale);
  int lastTop = 1 << 20;
  for (const Tick& t : m.y.ticks) {
    int py = static_cast<int>(std::floor(m.PixelY(t.pos)));
    int length = t.label.empty() ? kTickLength / 2 : kTickLength;
    FillRect(image, {m.plot.left - 1 - length, py, m.plot.left - 1, py + 1}, kFrame);
    int top = py - CapHeight(kTextScale) / 2;
    if (t.label.empty() || top + textHeight + kGap / 2 > lastTop) continue;
    DrawText(image, m.plot.left - 1 - kTickLength - kGap / 2, top, t.label, kInk, kTextScale,
             Align::kRight);
    lastTop = top;
  }
}

using Run = std::vector<Point>;

// Pixel polylines of a series, split where a point cannot be plotted.
std::vector<Run> SeriesRuns(const Series& s, const ChartSpec& spec, const Mapper& m) {
  std::vector<Run> runs(1);
  for (int i = 0; i < PointCount(s); ++i) {
    if (PointPlottable(s, i, spec))
      runs.back().push_back(m.ToPixel(s.x[i], s.y[i]));
    else if (!runs.back().empty())
      runs.emplace_back();
  }
  if (runs.back().empty()) runs.pop_back();
  return runs;
}

void DrawRuns(Image& image, const std::vector<Run>& runs, Rect clip, Rgb colour, int shape) {
  Coverage coverage(clip);
  for (const Run& run : runs) {
    for (size_t i = 1; i < run.size(); ++i) StrokeSegment(coverage, run[i - 1], run[i], kLineWidth);
    for (const Point& p : run) StampMarker(coverage, p, shape, kMarkerRadius);
  }
  coverage.Paint(image, colour);
}

struct LegendEntry {
  std::string label;
  Rgb colour;
  int shape;  // marker shape, or -1 for a row without a line sample
};

constexpr int kLegendPad = 8, kLegendSample = 34;
constexpr int kLegendInset = 10;  // legend box to plot frame

int LegendRowHeight(int scale) {
  return std::max(TextHeight(scale), 12) + kLegendPad / 2;
}

Rect LegendSize(const std::vector<LegendEntry>& entries, int scale) {
  int labelWidth = 0;
  for (const LegendEntry& e : entries) labelWidth = std::max(labelWidth, TextWidth(e.label, scale));
  int rows = static_cast<int>(entries.size());
  return {0, 0, 3 * kLegendPad + kLegendSample + labelWidth,
          2 * kLegendPad + rows * LegendRowHeight(scale) - kLegendPad / 2};
}

// How many sample points of the series' lines fall inside `box`.
int CountInside(Rect box, const std::vector<std::vector<Run>>& allRuns) {
  auto inside = [&](Point p) {
    return p.x >= box.left && p.x < box.right && p.y >= box.top && p.y < box.bottom;
  };
  int count = 0;
  for (const auto& runs : allRuns)
    for (const Run& run : runs)
      for (size_t i = 0; i < run.size(); ++i) {
        count += inside(run[i]) ? 16 : 0;  // hiding a marker costs more than a line
        if (i == 0) continue;
        for (int k = 1; k < 16; ++k) {
          double t = k / 16.0;
          count += inside({run[i - 1].x + t * (run[i].x - run[i - 1].x),
                           run[i - 1].y + t * (run[i].y - run[i - 1].y)});
        }
      }
  return count;
}

struct LegendPlace {
  Rect box;
  int scale = kTextScale;
  int hidden = -1;  // CountInside of the box; -1 before any place is tried
};

// Keeps the place that hides the least data; earlier places win ties.
void TryLegendPlace(LegendPlace& best, Rect box, int scale,
                    const std::vector<std::vector<Run>>& allRuns) {
  int hidden = CountInside(box, allRuns);
  if (best.hidden < 0 || hidden < best.hidden) best = {box, scale, hidden};
}

// The plot corner (top-right first) and text scale (kTextScale first) where
// the legend hides the least data; the large scale needs half the plot width.
LegendPlace PlaceLegend(const std::vector<LegendEntry>& entries, Rect plot,
                        const std::vector<std::vector<Run>>& allRuns) {
  LegendPlace best;
  for (int scale : {kTextScale, 1}) {
    Rect size = LegendSize(entries, scale);
    int w = size.right, h = size.bottom, inset = kLegendInset;
    if (scale != 1 && w > (plot.right - plot.left) / 2) continue;
    for (int top : {plot.top + inset, plot.bottom - inset - h})
      for (int left : {plot.right - inset - w, plot.left + inset})
        TryLegendPlace(best, {left, top, left + w, top + h}, scale, allRuns);
    if (best.hidden == 0) break;
  }
  return best;
}

void DrawLegendEntry(Image& image, const LegendEntry& e, int left, int rowTop, int scale) {
  int rowMid = rowTop + std::max(CapHeight(scale), 12) / 2;
  Rect clip{left, rowMid - 8, left + kLegendSample, rowMid + 8};
  Coverage coverage(clip);
  if (e.shape >= 0) {
    StrokeSegment(coverage, {left + 2.0, rowMid + 0.5}, {left + kLegendSample - 2.0, rowMid + 0.5},
                  kLineWidth);
    StampMarker(coverage, {left + kLegendSample / 2.0, rowMid + 0.5}, e.shape, kMarkerRadius);
  }
  coverage.Paint(image, e.colour);
  DrawText(image, left + kLegendSample + kLegendPad, rowMid - CapHeight(scale) / 2, e.label, kInk,
           scale, Align::kLeft);
}

// Entries cut to fit the plot at scale 1: long labels shortened, and rows past
// the plot's height replaced by a "+N more" row without a sample.
std::vector<LegendEntry> FitLegend(std::vector<LegendEntry> entries, Rect plot) {
  int labelWidth = plot.right - plot.left - 2 * kLegendInset - 3 * kLegendPad - kLegendSample;
  for (LegendEntry& e : entries) e.label = FitText(e.label, labelWidth, 1);
  int room = plot.bottom - plot.top - 2 * kLegendInset - 2 * kLegendPad + kLegendPad / 2;
  size_t rows = static_cast<size_t>(std::max(0, room / LegendRowHeight(1)));
  if (entries.size() <= rows) return entries;
  if (rows == 0) return {};
  size_t more = entries.size() - rows + 1;
  entries.resize(rows - 1);
  entries.push_back({"+" + std::to_string(more) + " more", kInk, -1});
  return entries;
}

void DrawLegend(Image& image, std::vector<LegendEntry> entries, Rect plot,
                const std::vector<std::vector<Run>>& allRuns) {
  entries = FitLegend(std::move(entries), plot);
  if (entries.empty()) return;
  LegendPlace place = PlaceLegend(entries, plot, allRuns);
  FillRect(image, place.box, kPaper);
  StrokeRect(image, place.box, kLegendBorder);
  int rowHeight = LegendRowHeight(place.scale);
  for (size_t i = 0; i < entries.size(); ++i)
    DrawLegendEntry(image, entries[i], place.box.left + kLegendPad,
                    place.box.top + kLegendPad + static_cast<int>(i) * rowHeight, place.scale);
}

void DrawFrame(Image& image, Rect plot) {
  StrokeRect(image, {plot.left - 1, plot.top - 1, plot.right + 1, plot.bottom + 1}, kFrame);
}

// Draws `text` at kTextScale, or smaller and shortened where wider than `maxWidth`.
void DrawFittedText(Image& image, int anchorX, int top, std::string_view text, int maxWidth,
                    Align align) {
  int scale = FitScale(text, maxWidth);
  DrawText(image, anchorX, top, FitText(text, maxWidth, scale), kInk, scale, align);
}

void DrawLabels(Image& image, const ChartSpec& spec, const Layout& layout, int width) {
  int maxWidth = width - 2 * kMargin;
  DrawFittedText(image, width / 2, layout.titleTop, spec.title, maxWidth, Align::kCenter);
  DrawFittedText(image, kMargin, layout.yLabelTop, spec.yLabel, maxWidth, Align::kLeft);
  int half = std::min(TextWidth(spec.xLabel, kTextScale), maxWidth) / 2;
  int xLabelCentre = std::clamp((layout.plot.left + layout.plot.right) / 2, kMargin + half,
                                width - kMargin - half);
  DrawFittedText(image, xLabelCentre, layout.xLabelTop, spec.xLabel, maxWidth, Align::kCenter);
}

// Draws each series in its palette colour and marker shape, collecting its
// pixel polylines (for legend placement) and, when labelled, its legend entry.
void DrawAllSeries(Image& image, const ChartSpec& spec, const std::vector<Series>& series,
                   const Mapper& mapper, std::vector<std::vector<Run>>& allRuns,
                   std::vector<LegendEntry>& entries) {
  for (size_t i = 0; i < series.size(); ++i) {
    Rgb colour = kPalette[i % kPaletteSize];
    int shape = static_cast<int>(i % kShapeCount);
    allRuns.push_back(SeriesRuns(series[i], spec, mapper));
    DrawRuns(image, allRuns.back(), mapper.plot, colour, shape);
    if (!series[i].label.empty()) entries.push_back({series[i].label, colour, shape});
  }
}

}  // namespace

Image PlotChart(const ChartSpec& spec, const std::vector<Series>& series) {
  int width = std::max(spec.width, kMinWidth), height = std::max(spec.height, kMinHeight);
  Image image(width, height, 3, 255);
  std::vector<double> xs, ys;
  CollectValues(spec, series, xs, ys);
  Axis xAxis = BuildAxis(xs, spec.logX), yAxis = BuildAxis(ys, spec.logY);
  Layout layout = ComputeLayout(spec, width, height, xAxis, yAxis);
  Mapper mapper{xAxis, yAxis, layout.plot};

  DrawGrid(image, mapper);
  std::vector<std::vector<Run>> allRuns;
  std::vector<LegendEntry> entries;
  DrawAllSeries(image, spec, series, mapper, allRuns, entries);
  DrawFrame(image, layout.plot);
  DrawXTicks(image, mapper, layout.xTickTop);
  DrawYTicks(image, mapper);
  DrawLegend(image, std::move(entries), layout.plot, allRuns);
  DrawLabels(image, spec, layout, width);
  return image;
}

}  // namespace penrelief::bench
