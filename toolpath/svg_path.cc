#include "toolpath/svg_path.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <string>

#include "core/safe_text.h"

namespace penrelief::toolpath::svg {
namespace {

double Cross(glm::dvec2 u, glm::dvec2 v) {
  return u.x * v.y - u.y * v.x;
}

}  // namespace

// Length of the SVG number at the start of `s` (sign, digits, fraction,
// exponent), 0 when there is none. "1e" and "1em" end before the "e".
size_t NumberLength(std::string_view s) {
  size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  size_t digits = 0;
  while (i < s.size() && IsDigit(s[i])) ++i, ++digits;
  if (i < s.size() && s[i] == '.') {
    size_t j = i + 1, frac = 0;
    while (j < s.size() && IsDigit(s[j])) ++j, ++frac;
    if (digits + frac > 0) i = j;
    digits += frac;
  }
  if (digits == 0) return 0;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    size_t j = i + 1;
    if (j < s.size() && (s[j] == '+' || s[j] == '-')) ++j;
    if (j < s.size() && IsDigit(s[j])) {
      while (j < s.size() && IsDigit(s[j])) ++j;
      i = j;
    }
  }
  return i;
}

// Parses the number at s[pos], advancing pos; false (pos kept) when there is
// no finite number there.
bool ParseNumberAt(std::string_view s, size_t& pos, double& out) {
  size_t n = NumberLength(s.substr(pos));
  if (n == 0) return false;
  std::string_view t = s.substr(pos, n);
  if (t.front() == '+') t.remove_prefix(1);
  double v = 0;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec != std::errc() || !std::isfinite(v)) return false;
  out = v;
  pos += n;
  return true;
}

void PolylineSink::CubicTo(glm::dvec2 c1, glm::dvec2 c2, glm::dvec2 p, glm::dvec2 from) {
  const glm::dvec2 p0 = m_.Apply(from), p1 = m_.Apply(c1), p2 = m_.Apply(c2), p3 = m_.Apply(p);
  const glm::dvec2 dd0 = 6.0 * (p0 - 2.0 * p1 + p2), dd1 = 6.0 * (p1 - 2.0 * p2 + p3);
  auto second = [&](double t) { return glm::length((1 - t) * dd0 + t * dd1); };
  const double minStep = 1.0 / 262144;
  double t = 0;
  while (t < 1) {
    double m = second(t);
    double h = m > 0 ? std::sqrt(8 * tol_ / m) : 1.0;
    for (int k = 0; k < 8; ++k) {
      h = std::min(std::max(h, minStep), 1 - t);
      double m2 = std::max(m, second(t + h));
      if (h * h * m2 <= 8 * tol_ || h <= minStep) break;
      h = 0.98 * std::sqrt(8 * tol_ / m2);
    }
    t = t + h >= 1 - 1e-12 ? 1.0 : t + h;
    if (t >= 1) break;
    double u = 1 - t;
    Push(u * u * u * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t * t * t * p3);
  }
  Push(p3);
}

void PolylineSink::ArcTo(glm::dvec2 c, double rx, double ry, double phi, double th0, double dth,
                         glm::dvec2 end) {
  const Affine local =
      m_ * Affine::Translate(c.x, c.y) * Affine::Rotate(phi) * Affine::Scale(rx, ry);
  const double stretch = local.MaxStretch();
  double step = std::numbers::pi / 2;
  if (stretch > tol_) step = std::min(step, 2 * std::acos(1 - tol_ / stretch));
  const int n = static_cast<int>(std::min(1e6, std::ceil(std::abs(dth) / step - 1e-9)));
  for (int k = 1; k < n; ++k) {
    double th = th0 + dth * k / n;
    Push(local.Apply({std::cos(th), std::sin(th)}));
  }
  Push(m_.Apply(end));
}

// The arc command from p0 to p1 in endpoint form (SVG 1.1 F.6.5 and F.6.6).
void EndpointArc(PolylineSink& sink, glm::dvec2 p0, double rx, double ry, double phiDeg, bool large,
                 bool sweep, glm::dvec2 p1) {
  if (p0 == p1) return;
  rx = std::abs(rx);
  ry = std::abs(ry);
  if (rx == 0 || ry == 0) {
    sink.LineTo(p1);
    return;
  }
  const double phi = phiDeg * std::numbers::pi / 180, cs = std::cos(phi), sn = std::sin(phi);
  const glm::dvec2 h = 0.5 * (p0 - p1);
  const double x1 = cs * h.x + sn * h.y, y1 = -sn * h.x + cs * h.y;
  const double lambda = x1 * x1 / (rx * rx) + y1 * y1 / (ry * ry);
  if (lambda > 1) {
    rx *= std::sqrt(lambda);
    ry *= std::sqrt(lambda);
  }
  const double rx2 = rx * rx, ry2 = ry * ry;
  const double den = rx2 * y1 * y1 + ry2 * x1 * x1;
  double coef = den > 0 ? std::sqrt(std::max(0.0, (rx2 * ry2 - den) / den)) : 0.0;
  if (large == sweep) coef = -coef;
  const double cxp = coef * rx * y1 / ry, cyp = -coef * ry * x1 / rx;
  const glm::dvec2 mid = 0.5 * (p0 + p1);
  const glm::dvec2 c(cs * cxp - sn * cyp + mid.x, sn * cxp + cs * cyp + mid.y);
  const glm::dvec2 u((x1 - cxp) / rx, (y1 - cyp) / ry), v((-x1 - cxp) / rx, (-y1 - cyp) / ry);
  const double th0 = std::atan2(u.y, u.x);
  double dth = std::atan2(Cross(u, v), glm::dot(u, v));
  if (!sweep && dth > 0) dth -= 2 * std::numbers::pi;
  if (sweep && dth < 0) dth += 2 * std::numbers::pi;
  sink.ArcTo(c, rx, ry, phi, th0, dth, p1);
}

Affine ParseTransform(const Source& src, const XmlNode& n, std::string_view attr) {
  const XmlAttr* a = n.Find(attr);
  Affine m;
  if (!a) return m;
  Scanner sc{a->value};
  while (!sc.AtEnd()) {
    sc.SkipCommaSpace();
    size_t start = sc.pos;
    while (sc.pos < sc.s.size() && IsAlpha(sc.s[sc.pos])) ++sc.pos;
    std::string_view fn = sc.s.substr(start, sc.pos - start);
    sc.SkipSpace();
    if (fn.empty() || sc.Peek() != '(') src.FailIn(n, *a, start, "expected a transform function");
    ++sc.pos;
    std::vector<double> args;
    double v = 0;
    while (sc.Number(v)) args.push_back(v);
    sc.SkipSpace();
    if (sc.Peek() != ')') src.FailIn(n, *a, sc.pos, "expected a number or ')'");
    ++sc.pos;
    auto want = [&](size_t lo, size_t hi) {
      if (args.size() < lo || args.size() > hi)
        src.FailIn(n, *a, start, "wrong number of arguments to " + EscapeControl(fn));
    };
    const double rad = args.empty() ? 0 : args[0] * std::numbers::pi / 180;
    if (fn == "matrix") {
      want(6, 6);
      m = m * Affine{args[0], args[1], args[2], args[3], args[4], args[5]};
    } else if (fn == "translate") {
      want(1, 2);
      m = m * Affine::Translate(args[0], args.size() > 1 ? args[1] : 0);
    } else if (fn == "scale") {
      want(1, 2);
      m = m * Affine::Scale(args[0], args.size() > 1 ? args[1] : args[0]);
    } else if (fn == "rotate") {
      if (args.size() == 2) want(1, 1);
      want(1, 3);
      double cx = args.size() == 3 ? args[1] : 0, cy = args.size() == 3 ? args[2] : 0;
      m = m * Affine::Translate(cx, cy) * Affine::Rotate(rad) * Affine::Translate(-cx, -cy);
    } else if (fn == "skewX") {
      want(1, 1);
      m = m * Affine{1, 0, std::tan(rad), 1, 0, 0};
    } else if (fn == "skewY") {
      want(1, 1);
      m = m * Affine{1, std::tan(rad), 0, 1, 0, 0};
    } else {
      src.FailIn(n, *a, start, "unknown transform function " + EscapeControl(fn));
    }
  }
  return m;
}

namespace {

// Reads path data command by command into a sink, keeping the current point,
// the subpath's start and the last control points for the smooth curves.
class PathReader {
 public:
  PathReader(const Source& src, const XmlNode& n, const XmlAttr& d, PolylineSink& sink)
      : src_(src), n_(n), d_(d), sink_(sink), sc_{d.value} {}

  void Read() {
    while (!sc_.AtEnd()) {
      const char upper = NextCommand();
      base_ = rel_ ? cur_ : glm::dvec2(0);
      if (upper != 'M' && upper != 'Z' && !subpathOpen_) {
        sink_.MoveTo(cur_);
        subpathOpen_ = true;
      }
      if (!Line(upper)) Curve(upper);
      prev_ = upper;
    }
  }

 private:
  // The command letter at the scanner (or the one repeating), upper case; sets rel_.
  char NextCommand() {
    const size_t at = sc_.pos;
    if (IsAlpha(sc_.Peek())) {
      cmd_ = sc_.s[sc_.pos++];
      if (std::string_view("MmLlHhVvCcSsQqTtAaZz").find(cmd_) == std::string_view::npos)
        src_.FailIn(n_, d_, at, std::string("unknown path command '") + cmd_ + "'");
    } else if (cmd_ == 0) {
      src_.FailIn(n_, d_, at, "path data must begin with a moveto (M or m)");
    } else if (cmd_ == 'Z' || cmd_ == 'z') {
      src_.FailIn(n_, d_, at, "a number after closepath");
    }
    if (prev_ == 0 && cmd_ != 'M' && cmd_ != 'm')
      src_.FailIn(n_, d_, at, "path data must begin with a moveto (M or m)");
    rel_ = cmd_ >= 'a';
    return static_cast<char>(rel_ ? cmd_ - 'a' + 'A' : cmd_);
  }
  double Number() {
    double v = 0;
    if (!sc_.Number(v))
      src_.FailIn(n_, d_, sc_.pos, std::string("expected a number for '") + cmd_ + "'");
    return v;
  }
  glm::dvec2 Point() {
    double x = Number();
    return base_ + glm::dvec2(x, Number());
  }
  bool Flag() {
    bool f = false;
    if (!sc_.Flag(f)) src_.FailIn(n_, d_, sc_.pos, "expected an arc flag (0 or 1)");
    return f;
  }

  // Moveto, the lines and closepath; false for a curve command.
  bool Line(char upper) {
    switch (upper) {
      case 'M':
        cur_ = start_ = Point();
        sink_.MoveTo(cur_);
        subpathOpen_ = true;
        cmd_ = rel_ ? 'l' : 'L';  // further pairs are lines
        return true;
      case 'L':
        cur_ = Point();
        break;
      case 'H':
        cur_.x = base_.x + Number();
        break;
      case 'V':
        cur_.y = base_.y + Number();
        break;
      case 'Z':
        if (subpathOpen_) sink_.Close();
        subpathOpen_ = false;
        cur_ = start_;
        return true;
      default:
        return false;
    }
    sink_.LineTo(cur_);
    return true;
  }

  void Curve(char upper) {
    glm::dvec2 c1 = cur_, c2, p;
    switch (upper) {
      case 'S':
        if (prev_ == 'C' || prev_ == 'S') c1 = 2.0 * cur_ - lastCubic_;
        [[fallthrough]];
      case 'C':
        if (upper == 'C') c1 = Point();
        c2 = Point(), p = Point();
        sink_.CubicTo(c1, c2, p, cur_);
        lastCubic_ = c2;
        break;
      case 'T':
        if (prev_ == 'Q' || prev_ == 'T') c1 = 2.0 * cur_ - lastQuad_;
        [[fallthrough]];
      case 'Q':
        if (upper == 'Q') c1 = Point();
        p = Point();
        sink_.QuadTo(c1, p, cur_);
        lastQuad_ = c1;
        break;
      default: {  // A
        double rx = Number(), ry = Number(), phi = Number();
        bool large = Flag(), sweep = Flag();
        p = Point();
        EndpointArc(sink_, cur_, rx, ry, phi, large, sweep, p);
      }
    }
    cur_ = p;
  }

  const Source& src_;
  const XmlNode& n_;
  const XmlAttr& d_;
  PolylineSink& sink_;
  Scanner sc_;
  glm::dvec2 cur_{0}, start_{0}, base_{0}, lastCubic_{0}, lastQuad_{0};
  char cmd_ = 0, prev_ = 0;
  bool rel_ = false, subpathOpen_ = false;
};

}  // namespace

void ParsePathData(const Source& src, const XmlNode& n, const XmlAttr& d, PolylineSink& sink) {
  PathReader(src, n, d, sink).Read();
}

}  // namespace penrelief::toolpath::svg
