// SVG's numbers, transforms and path data, as polylines on the page: every
// path command (absolute and relative, implicit repeats), curves and arcs
// flattened so that each chord stays within a tolerance of the exact curve
// (SVG 1.1 section 8 and appendix F.6).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "toolpath/svg_xml.h"

namespace penrelief::toolpath::svg {

// Length of the SVG number at the start of `s` (sign, digits, fraction,
// exponent), 0 when there is none. "1e" and "1em" end before the "e".
size_t NumberLength(std::string_view s);

// Parses the number at s[pos], advancing pos; false (pos kept) when there is
// no finite number there.
bool ParseNumberAt(std::string_view s, size_t& pos, double& out);

// Numbers separated by white space and at most one comma, as in path data,
// points, viewBox and transform arguments.
struct Scanner {
  std::string_view s;
  size_t pos = 0;

  void SkipSpace() {
    while (pos < s.size() && IsSpace(s[pos])) ++pos;
  }
  void SkipCommaSpace() {
    SkipSpace();
    if (pos < s.size() && s[pos] == ',') {
      ++pos;
      SkipSpace();
    }
  }
  bool AtEnd() {
    SkipSpace();
    return pos >= s.size();
  }
  char Peek() const { return pos < s.size() ? s[pos] : '\0'; }
  bool Number(double& v) {
    SkipCommaSpace();
    return ParseNumberAt(s, pos, v);
  }
  bool Flag(bool& f) {
    SkipCommaSpace();
    if (pos < s.size() && (s[pos] == '0' || s[pos] == '1')) {
      f = s[pos++] == '1';
      return true;
    }
    return false;
  }
};

// x' = a x + c y + e, y' = b x + d y + f, as SVG's matrix(a b c d e f).
struct Affine {
  double a = 1, b = 0, c = 0, d = 1, e = 0, f = 0;

  glm::dvec2 Apply(glm::dvec2 p) const { return {a * p.x + c * p.y + e, b * p.x + d * p.y + f}; }
  // This after m.
  Affine operator*(const Affine& m) const {
    return {a * m.a + c * m.b, b * m.a + d * m.b,     a * m.c + c * m.d,
            b * m.c + d * m.d, a * m.e + c * m.f + e, b * m.e + d * m.f + f};
  }
  double Det() const { return a * d - b * c; }
  // The largest singular value of the linear part: how far it stretches.
  double MaxStretch() const {
    double s = a * a + b * b + c * c + d * d, det = Det();
    return std::sqrt(0.5 * (s + std::sqrt(std::max(0.0, s * s - 4 * det * det))));
  }
  static Affine Translate(double x, double y) { return {1, 0, 0, 1, x, y}; }
  static Affine Scale(double x, double y) { return {x, 0, 0, y, 0, 0}; }
  static Affine Rotate(double rad) {
    return {std::cos(rad), std::sin(rad), -std::sin(rad), std::cos(rad), 0, 0};
  }
};

// Builds polylines in page millimetres from user-space geometry: points are
// transformed first, then curves are flattened so that every chord stays
// within `tol` of the exact curve.
class PolylineSink {
 public:
  // Thrown when the points made pass `maxPoints`.
  struct OverBudget {};

  PolylineSink(const Affine& m, double tol, int64_t maxPoints)
      : m_(m), tol_(tol), maxPoints_(maxPoints) {}

  void MoveTo(glm::dvec2 p) {
    Flush();
    Push(m_.Apply(p));
  }
  void LineTo(glm::dvec2 p) { Push(m_.Apply(p)); }
  void QuadTo(glm::dvec2 c, glm::dvec2 p, glm::dvec2 from) {
    // The same curve as a cubic.
    CubicTo(from + (c - from) * (2.0 / 3.0), p + (c - p) * (2.0 / 3.0), p, from);
  }
  // A cubic from `from` (the current point, user space). The error of a chord
  // over [t, t + h] is at most h^2 / 8 * max |B''| there, and B'' is linear in
  // t, so steps are chosen from |B''| at both ends.
  void CubicTo(glm::dvec2 c1, glm::dvec2 c2, glm::dvec2 p, glm::dvec2 from);

  // The elliptic arc c + R(phi) (rx cos th, ry sin th) for th from th0 over
  // dth, ending exactly at `end`. A chord over a step s deviates at most
  // (1 - cos(s / 2)) times the largest stretch of the arc's linear map.
  void ArcTo(glm::dvec2 c, double rx, double ry, double phi, double th0, double dth,
             glm::dvec2 end);
  void Close() {
    if (!cur_.empty() && cur_.back() != cur_.front()) Push(cur_.front());
    Flush();
  }
  void Flush() {
    if (cur_.size() >= 2) lines_.push_back(std::move(cur_));
    cur_.clear();
  }
  std::vector<std::vector<glm::dvec2>>& Lines() {
    Flush();
    return lines_;
  }

 private:
  void Push(glm::dvec2 p) {
    if (++made_ > maxPoints_) throw OverBudget{};
    cur_.push_back(p);
  }

  Affine m_;
  double tol_;
  int64_t maxPoints_, made_ = 0;
  std::vector<glm::dvec2> cur_;
  std::vector<std::vector<glm::dvec2>> lines_;
};

// The arc command from p0 to p1 in endpoint form (SVG 1.1 F.6.5 and F.6.6).
void EndpointArc(PolylineSink& sink, glm::dvec2 p0, double rx, double ry, double phiDeg, bool large,
                 bool sweep, glm::dvec2 p1);

// A transform list (transform="translate(1 2) rotate(30)") as one Affine.
Affine ParseTransform(const Source& src, const XmlNode& n, std::string_view attr = "transform");

// The path data `d` of element `n` into `sink`, in the element's user space.
void ParsePathData(const Source& src, const XmlNode& n, const XmlAttr& d, PolylineSink& sink);

}  // namespace penrelief::toolpath::svg
