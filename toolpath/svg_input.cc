#include "toolpath/svg_input.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <iostream>
#include <numbers>
#include <optional>
#include <unordered_map>
#include <vector>

#include <pugixml.hpp>

#include "core/error.h"
#include "core/limits.h"
#include "core/safe_text.h"

namespace penrelief::toolpath {
namespace {

constexpr double kMmPerPx = 25.4 / 96.0;
constexpr int kMaxUseDepth = 32;
constexpr double kMinToleranceMm = 1e-6;

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f';
}
bool IsDigit(char c) {
  return c >= '0' && c <= '9';
}
bool IsAlpha(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsSpace(s.back())) s.remove_suffix(1);
  return s;
}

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

// ---------------------------------------------------------------- XML

struct XmlAttr {
  std::string name, value;
  int line = 0;  // where the value starts
};

struct XmlNode {
  std::string name;
  std::vector<XmlAttr> attrs;
  std::vector<uint32_t> children;
  int line = 0;

  const XmlAttr* Find(std::string_view n) const {
    for (const XmlAttr& a : attrs)
      if (a.name == n) return &a;
    return nullptr;
  }
};

void AppendUtf8(std::string& out, uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

// The XML under the SVG: pugixml parses (without recursion, no entity
// expansion of its own); this turns its tree into a flat element list with line
// numbers, decoding character references and the DOCTYPE's internal entities
// (as Illustrator writes them), with the total expansion bounded.
class XmlReader {
 public:
  XmlReader(std::string_view text, const std::string& name, const InputLimits& limits)
      : text_(text), name_(name), limits_(limits) {
    for (size_t i = 0; i < text_.size(); ++i)
      if (text_[i] == '\n') newlines_.push_back(i);
  }

  // All elements in document order; the root is nodes[0].
  std::vector<XmlNode> Parse() {
    buffer_.assign(text_.begin(), text_.end());
    pugi::xml_document doc;
    const unsigned options = pugi::parse_minimal | pugi::parse_doctype | pugi::parse_fragment;
    pugi::xml_parse_result result =
        doc.load_buffer_inplace(buffer_.data(), buffer_.size(), options, pugi::encoding_utf8);
    if (!result) {
      const size_t at =
          std::min(text_.size(), static_cast<size_t>(std::max<ptrdiff_t>(0, result.offset)));
      Fail(LineAt(at), XmlError(result, at));
    }
    std::vector<XmlNode> nodes;
    size_t first = text_.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
    while (first < text_.size() && IsSpace(text_[first])) ++first;
    if (first < text_.size() && text_[first] != '<')
      Fail(LineAt(first), "text outside the root element");
    for (pugi::xml_node top = doc.first_child(); top; top = top.next_sibling()) {
      if (top.type() == pugi::node_pcdata)
        Fail(LineOfPointer(top.value(), 1), "text outside the root element");
      if (top.type() == pugi::node_doctype) ReadDoctype(top);
      if (top.type() != pugi::node_element) continue;
      if (!nodes.empty())
        Fail(LineOf(top), "a second root element <" + std::string(top.name()) + ">");
      // Depth first, children in order, with an explicit stack.
      struct Item {
        pugi::xml_node node;
        uint32_t parent;
        int depth;
      };
      std::vector<Item> stack{{top, UINT32_MAX, 1}};
      while (!stack.empty()) {
        Item it = stack.back();
        stack.pop_back();
        if (it.depth > limits_.maxDepth)
          FailLimit(Limit::Depth, LineOf(it.node),
                    "elements nest deeper than the limit of " + std::to_string(limits_.maxDepth));
        const uint32_t idx = static_cast<uint32_t>(nodes.size());
        nodes.push_back(Convert(it.node));
        if (it.parent != UINT32_MAX) nodes[it.parent].children.push_back(idx);
        const size_t mark = stack.size();
        for (pugi::xml_node c = it.node.first_child(); c; c = c.next_sibling())
          if (c.type() == pugi::node_element) stack.push_back({c, idx, it.depth + 1});
        std::reverse(stack.begin() + static_cast<ptrdiff_t>(mark), stack.end());
      }
    }
    if (nodes.empty()) Fail(1, "no root element: not an SVG file");
    return nodes;
  }

 private:
  [[noreturn]] void Fail(int line, const std::string& what) const {
    ThrowData(name_ + ":" + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void FailLimit(Limit which, int line, const std::string& what) const {
    throw LimitExceeded(which, name_ + ":" + std::to_string(line) + ": " + what);
  }
  int LineAt(size_t offset) const {
    return 1 + static_cast<int>(std::lower_bound(newlines_.begin(), newlines_.end(), offset) -
                                newlines_.begin());
  }
  // The line of a pointer into the parse buffer; `fallback` when it is not in it.
  int LineOfPointer(const char* p, int fallback) const {
    if (p < buffer_.data() || p >= buffer_.data() + buffer_.size()) return fallback;
    return LineAt(static_cast<size_t>(p - buffer_.data()));
  }
  int LineOf(const pugi::xml_node& n) const {
    return LineAt(static_cast<size_t>(std::max<ptrdiff_t>(0, n.offset_debug())));
  }

  // The end tag at or just before `at`, e.g. "</g>"; empty when there is none.
  std::string EndTagNear(size_t at) const {
    size_t lt = text_.rfind("</", at);
    if (lt == std::string_view::npos || at - lt > 256) return {};
    size_t end = lt + 2;
    while (end < text_.size() && !IsSpace(text_[end]) && text_[end] != '>') ++end;
    return "</" + EscapeControl(text_.substr(lt + 2, std::min<size_t>(end - lt - 2, 64))) + ">";
  }

  std::string XmlError(const pugi::xml_parse_result& r, size_t at) const {
    if (r.status == pugi::status_end_element_mismatch) {
      if (Trim(text_.substr(std::min(at, text_.size()))).empty())
        return "an element is not closed before the end";
      if (std::string tag = EndTagNear(at); !tag.empty())
        return tag + " does not close the element open there";
    }
    switch (r.status) {
      case pugi::status_bad_comment:
        return "unterminated or malformed comment";
      case pugi::status_bad_cdata:
        return "unterminated or malformed CDATA section";
      case pugi::status_bad_pi:
        return "malformed processing instruction or XML declaration";
      case pugi::status_bad_doctype:
        return "malformed DOCTYPE";
      case pugi::status_bad_start_element:
        return "malformed or unclosed start tag";
      case pugi::status_bad_attribute:
        return "malformed attribute (values must be quoted)";
      case pugi::status_bad_end_element:
        return "malformed end tag";
      case pugi::status_end_element_mismatch:
        return "an end tag does not match the open element";
      case pugi::status_unrecognized_tag:
        return "unexpected markup";
      case pugi::status_no_document_element:
        return "no root element: not an SVG file";
      default:
        return std::string("not well-formed XML: ") + r.description();
    }
  }

  XmlNode Convert(const pugi::xml_node& n) {
    XmlNode out;
    out.name = n.name();
    out.line = LineOf(n);
    for (pugi::xml_attribute a = n.first_attribute(); a; a = a.next_attribute()) {
      XmlAttr attr;
      attr.name = a.name();
      attr.line = LineOfPointer(a.value(), out.line);
      if (out.Find(attr.name)) Fail(attr.line, "duplicate attribute " + attr.name);
      std::string_view raw = a.value();
      if (raw.find('<') != std::string_view::npos)
        Fail(attr.line, "'<' inside the value of attribute " + attr.name);
      attr.value = Decode(raw, attr.line);
      out.attrs.push_back(std::move(attr));
    }
    return out;
  }

  // Character and entity references in `raw`; the text entities add counts
  // against the expansion limit.
  std::string Decode(std::string_view raw, int line) {
    std::string out;
    out.reserve(raw.size());
    for (size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] != '&') {
        size_t amp = std::min(raw.find('&', i), raw.size());
        out.append(raw.substr(i, amp - i));
        i = amp - 1;
        continue;
      }
      size_t semi = raw.find(';', i);
      if (semi == std::string_view::npos || semi - i > 64)
        Fail(line, "'&' not followed by an entity reference");
      std::string_view ent = raw.substr(i + 1, semi - i - 1);
      if (!ent.empty() && ent[0] == '#') {
        uint32_t cp = 0;
        bool hex = ent.size() > 1 && (ent[1] == 'x' || ent[1] == 'X');
        std::string_view digits = ent.substr(hex ? 2 : 1);
        auto r = std::from_chars(digits.data(), digits.data() + digits.size(), cp, hex ? 16 : 10);
        if (digits.empty() || r.ec != std::errc() || r.ptr != digits.data() + digits.size() ||
            cp == 0 || cp > 0x10FFFF)
          Fail(line, "bad character reference &" + EscapeControl(ent) + ";");
        AppendUtf8(out, cp);
      } else if (ent == "amp") {
        out += '&';
      } else if (ent == "lt") {
        out += '<';
      } else if (ent == "gt") {
        out += '>';
      } else if (ent == "quot") {
        out += '"';
      } else if (ent == "apos") {
        out += '\'';
      } else if (auto it = entities_.find(std::string(ent)); it != entities_.end()) {
        expanded_ += static_cast<int64_t>(it->second.size());
        if (expanded_ > limits_.maxEntityBytes)
          Fail(line, "entity expansion passes its limit of " +
                         std::to_string(limits_.maxEntityBytes) +
                         " bytes (nested entities, \"billion laughs\"?); expand the entities "
                         "before reading the file");
        out += it->second;
      } else {
        Fail(line, "unknown entity &" + EscapeControl(ent) + ";");
      }
      i = semi;
    }
    return out;
  }

  // General entities declared in the internal subset, <!ENTITY name "value">,
  // each value decoded with the entities declared before it.
  void ReadDoctype(const pugi::xml_node& doctype) {
    std::string_view s = doctype.value();
    const int line = LineOfPointer(doctype.value(), 1);
    size_t open = s.find('[');
    if (open == std::string_view::npos) return;
    size_t pos = open + 1;
    while ((pos = s.find("<!ENTITY", pos)) != std::string_view::npos) {
      pos += 8;
      auto skipSpace = [&] {
        while (pos < s.size() && IsSpace(s[pos])) ++pos;
      };
      skipSpace();
      const bool parameter = pos < s.size() && s[pos] == '%';
      if (parameter) ++pos, skipSpace();
      size_t start = pos;
      while (pos < s.size() && !IsSpace(s[pos]) && s[pos] != '"' && s[pos] != '\'' && s[pos] != '>')
        ++pos;
      std::string ent(s.substr(start, pos - start));
      skipSpace();
      if (ent.empty() || pos >= s.size() || (s[pos] != '"' && s[pos] != '\'')) continue;
      const char quote = s[pos];
      size_t end = s.find(quote, pos + 1);
      if (end == std::string_view::npos) Fail(line, "unterminated entity value");
      std::string value =
          Decode(s.substr(pos + 1, end - pos - 1), LineOfPointer(s.data() + pos, line));
      pos = end + 1;
      if (!parameter) entities_.emplace(ent, std::move(value));
    }
  }

  std::string_view text_;
  const std::string& name_;
  const InputLimits& limits_;
  std::vector<size_t> newlines_;
  std::vector<char> buffer_;
  std::unordered_map<std::string, std::string> entities_;
  int64_t expanded_ = 0;
};

// ---------------------------------------------------------------- geometry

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

double Cross(glm::dvec2 u, glm::dvec2 v) {
  return u.x * v.y - u.y * v.x;
}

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
  void CubicTo(glm::dvec2 c1, glm::dvec2 c2, glm::dvec2 p, glm::dvec2 from) {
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
  // The elliptic arc c + R(phi) (rx cos th, ry sin th) for th from th0 over
  // dth, ending exactly at `end`. A chord over a step s deviates at most
  // (1 - cos(s / 2)) times the largest stretch of the arc's linear map.
  void ArcTo(glm::dvec2 c, double rx, double ry, double phi, double th0, double dth,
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

// ---------------------------------------------------------------- SVG

struct Declared {
  std::string_view value;
  int line = 0;
};

// Inherited presentation state.
struct Style {
  bool strokeNone = false;
  bool hidden = false;
  std::optional<double> strokeWidth;  // user units of the element using it
};

struct Context {
  Affine ctm;  // user space to page mm
  Style style;
  glm::dvec2 viewport{0};  // user units, for percentages
  int layer = -1;          // -1: the default layer
  int useDepth = 0;
};

struct UnitLength {
  double value = 0;
  std::string_view unit;
};

// "12.5mm" as 12.5 and "mm"; none when it does not start with a number.
std::optional<UnitLength> SplitLength(std::string_view text) {
  text = Trim(text);
  size_t pos = 0;
  UnitLength l;
  if (!ParseNumberAt(text, pos, l.value)) return std::nullopt;
  l.unit = Trim(text.substr(pos));
  return l;
}

// Millimetres per absolute unit ("" and px are 1/96 in), 0 for others.
double MmPerUnit(std::string_view unit) {
  if (unit.empty() || unit == "px") return kMmPerPx;
  if (unit == "mm") return 1;
  if (unit == "cm") return 10;
  if (unit == "in") return 25.4;
  if (unit == "pt") return 25.4 / 72;
  if (unit == "pc") return 25.4 / 6;
  return 0;
}

std::string_view LocalName(std::string_view n) {
  if (n.substr(0, 4) == "svg:") n.remove_prefix(4);
  return n;
}

class SvgReader {
 public:
  SvgReader(const std::vector<XmlNode>& nodes, const std::string& name,
            const SvgReadOptions& options)
      : nodes_(nodes), name_(name), options_(options) {
    tol_ = std::max(options.flattenToleranceMm, kMinToleranceMm);
    if (!(options.flattenToleranceMm > 0))
      ThrowUsage("flatten tolerance must be positive, got " +
                 std::to_string(options.flattenToleranceMm));
    for (uint32_t i = 0; i < nodes_.size(); ++i)
      if (const XmlAttr* id = nodes_[i].Find("id")) ids_.emplace(id->value, i);
  }

  Drawing Read() {
    const XmlNode& root = nodes_[0];
    if (LocalName(root.name) != "svg")
      Fail(root.line, "the root element is <" + root.name + ">, not <svg>");
    std::optional<std::array<double, 4>> vb = ViewBox(root);
    std::optional<double> w = PageLength(root, "width"), h = PageLength(root, "height");
    if (vb) {
      const double aspect = (*vb)[3] / (*vb)[2];
      if (!w && !h) w = (*vb)[2] * kMmPerPx, h = (*vb)[3] * kMmPerPx;
      if (!w) w = *h / aspect;
      if (!h) h = *w * aspect;
    } else if (!w || !h) {
      Fail(root.line, "no page size: <svg> has no width and height and no viewBox");
    }
    drawing_.pageWidthMm = *w;
    drawing_.pageHeightMm = *h;
    Context ctx;
    if (vb) {
      ctx.ctm = ViewBoxTransform(root, *vb, *w, *h);
      ctx.viewport = {(*vb)[2], (*vb)[3]};
    } else {
      ctx.ctm = Affine::Scale(kMmPerPx, kMmPerPx);
      ctx.viewport = glm::dvec2(*w, *h) / kMmPerPx;
    }
    Walk(0, ctx);
    return std::move(drawing_);
  }

 private:
  [[noreturn]] void Fail(int line, const std::string& what) const {
    ThrowData(name_ + ":" + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void FailLimit(Limit which, int line, const std::string& what) const {
    throw LimitExceeded(which, name_ + ":" + std::to_string(line) + ": " + what);
  }
  // An error inside an attribute value, at the line of `offset` in it.
  [[noreturn]] void FailIn(const XmlNode& node, const XmlAttr& a, size_t offset,
                           const std::string& what) const {
    offset = std::min(offset, a.value.size());
    int line =
        a.line + static_cast<int>(std::count(
                     a.value.begin(), a.value.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
    std::string near = offset < a.value.size()
                           ? " at " + Quote(std::string_view(a.value).substr(
                                          offset, std::min<size_t>(12, a.value.size() - offset)))
                           : " at the end";
    Fail(line, "<" + node.name + "> " + a.name + ": " + what + near);
  }
  void WarnOnce(bool& warned, const std::string& what) {
    if (warned) return;
    warned = true;
    std::cerr << name_ << ": warning: " << what << "\n";
  }

  // A presentation property: style="" wins over the attribute; "inherit" is none.
  std::optional<Declared> Property(const XmlNode& n, std::string_view prop) const {
    std::optional<Declared> found;
    if (const XmlAttr* st = n.Find("style")) {
      std::string_view rest = st->value;
      while (!rest.empty()) {
        size_t semi = rest.find(';');
        std::string_view decl = rest.substr(0, semi);
        rest = semi == std::string_view::npos ? std::string_view() : rest.substr(semi + 1);
        size_t colon = decl.find(':');
        if (colon == std::string_view::npos || Trim(decl.substr(0, colon)) != prop) continue;
        std::string_view value = Trim(decl.substr(colon + 1));
        if (size_t bang = value.find('!'); bang != std::string_view::npos)
          value = Trim(value.substr(0, bang));
        found = Declared{value, st->line};
      }
    }
    if (!found)
      if (const XmlAttr* a = n.Find(prop)) found = Declared{Trim(a->value), a->line};
    if (found && found->value == "inherit") found.reset();
    return found;
  }

  // A length in user units: a number with an optional unit; `percentOf` is 100%.
  static std::optional<double> ToUserUnits(std::string_view text, double percentOf) {
    std::optional<UnitLength> l = SplitLength(text);
    if (!l) return std::nullopt;
    if (l->unit.empty() || l->unit == "px") return l->value;
    if (l->unit == "%") return l->value / 100 * percentOf;
    const double mmPerUnit = MmPerUnit(l->unit);
    if (mmPerUnit == 0) return std::nullopt;
    return l->value * mmPerUnit / kMmPerPx;
  }
  double Length(const XmlNode& n, std::string_view attr, double percentOf,
                double fallback = 0) const {
    const XmlAttr* a = n.Find(attr);
    if (!a) return fallback;
    std::optional<double> v = ToUserUnits(a->value, percentOf);
    if (!v) FailIn(n, *a, 0, "bad length");
    return *v;
  }
  // width/height of an <svg> in mm; none when absent or a percentage.
  std::optional<double> PageLength(const XmlNode& n, std::string_view attr) const {
    const XmlAttr* a = n.Find(attr);
    if (!a) return std::nullopt;
    std::optional<UnitLength> l = SplitLength(a->value);
    if (!l) FailIn(n, *a, 0, "bad length");
    if (l->unit == "%") return std::nullopt;
    const double mmPerUnit = MmPerUnit(l->unit);
    if (mmPerUnit == 0) FailIn(n, *a, 0, "unknown unit " + Quote(l->unit));
    if (!(l->value > 0)) FailIn(n, *a, 0, "page size must be positive");
    return l->value * mmPerUnit;
  }
  std::optional<std::array<double, 4>> ViewBox(const XmlNode& n) const {
    const XmlAttr* a = n.Find("viewBox");
    if (!a || Trim(a->value).empty()) return std::nullopt;
    Scanner sc{a->value};
    std::array<double, 4> vb{};
    for (double& v : vb)
      if (!sc.Number(v)) FailIn(n, *a, sc.pos, "expected four numbers");
    if (!sc.AtEnd()) FailIn(n, *a, sc.pos, "expected four numbers");
    if (!(vb[2] > 0 && vb[3] > 0)) FailIn(n, *a, 0, "width and height must be positive");
    return vb;
  }
  // The viewBox onto a w x h viewport with preserveAspectRatio.
  Affine ViewBoxTransform(const XmlNode& n, const std::array<double, 4>& vb, double w,
                          double h) const {
    std::string_view par = "xMidYMid meet";
    if (const XmlAttr* a = n.Find("preserveAspectRatio")) par = a->value;
    Scanner sc{par};
    sc.SkipSpace();
    std::vector<std::string_view> words;
    while (!sc.AtEnd()) {
      size_t start = sc.pos;
      while (sc.pos < par.size() && !IsSpace(par[sc.pos])) ++sc.pos;
      words.push_back(par.substr(start, sc.pos - start));
    }
    if (!words.empty() && words[0] == "defer") words.erase(words.begin());
    std::string_view align = words.empty() ? "xMidYMid" : words[0];
    bool slice = words.size() > 1 && words[1] == "slice";
    double sx = w / vb[2], sy = h / vb[3];
    if (align == "none") return {sx, 0, 0, sy, -vb[0] * sx, -vb[1] * sy};
    auto fraction = [&](char axis) {
      size_t at = align.find(axis);
      if (at == std::string_view::npos || at + 4 > align.size()) {
        const XmlAttr* a = n.Find("preserveAspectRatio");
        FailIn(n, *a, 0, "unknown alignment");
      }
      std::string_view which = align.substr(at + 1, 3);
      if (which == "Min") return 0.0;
      if (which == "Mid") return 0.5;
      if (which == "Max") return 1.0;
      const XmlAttr* a = n.Find("preserveAspectRatio");
      FailIn(n, *a, 0, "unknown alignment");
    };
    double s = slice ? std::max(sx, sy) : std::min(sx, sy);
    return {s,
            0,
            0,
            s,
            -vb[0] * s + (w - vb[2] * s) * fraction('x'),
            -vb[1] * s + (h - vb[3] * s) * fraction('Y')};
  }

  Affine Transform(const XmlNode& n, std::string_view attr = "transform") const {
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
      if (fn.empty() || sc.Peek() != '(') FailIn(n, *a, start, "expected a transform function");
      ++sc.pos;
      std::vector<double> args;
      double v = 0;
      while (sc.Number(v)) args.push_back(v);
      sc.SkipSpace();
      if (sc.Peek() != ')') FailIn(n, *a, sc.pos, "expected a number or ')'");
      ++sc.pos;
      auto want = [&](size_t lo, size_t hi) {
        if (args.size() < lo || args.size() > hi)
          FailIn(n, *a, start, "wrong number of arguments to " + EscapeControl(fn));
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
        FailIn(n, *a, start, "unknown transform function " + EscapeControl(fn));
      }
    }
    return m;
  }

  // The style of `n` given its parent's; false when display is none.
  bool ApplyStyle(const XmlNode& n, Style& s, const Context& ctx) const {
    if (auto d = Property(n, "display"); d && d->value == "none") return false;
    if (auto v = Property(n, "visibility"))
      s.hidden = v->value == "hidden" || v->value == "collapse";
    if (auto v = Property(n, "stroke")) s.strokeNone = v->value == "none";
    if (auto v = Property(n, "stroke-width")) {
      std::optional<double> w = ToUserUnits(v->value, glm::length(ctx.viewport) / std::sqrt(2.0));
      if (!w || *w < 0) Fail(v->line, "<" + n.name + "> bad stroke-width " + Quote(v->value));
      s.strokeWidth = *w;
    }
    return true;
  }

  uint16_t LayerIndex(const std::string& name) {
    auto it = std::find(drawing_.layers.begin(), drawing_.layers.end(), name);
    if (it != drawing_.layers.end()) return static_cast<uint16_t>(it - drawing_.layers.begin());
    if (drawing_.layers.size() >= 65535) ThrowData(name_ + ": more than 65535 layers");
    drawing_.layers.push_back(name);
    return static_cast<uint16_t>(drawing_.layers.size() - 1);
  }

  // One element to visit with the context its parent gives it.
  struct Visit {
    uint32_t idx;
    Context ctx;
    bool topLevel;
  };

  // Visits the tree depth first in document order, with an explicit stack (no
  // recursion: nesting is bounded only by the depth limit).
  void Walk(uint32_t root, const Context& rootCtx) {
    std::vector<Visit> stack{{root, rootCtx, false}};
    while (!stack.empty()) {
      Visit v = std::move(stack.back());
      stack.pop_back();
      VisitOne(v, stack);
    }
  }

  // Pushes `children` of a node in reverse, so that they pop in order.
  static void PushChildren(std::vector<Visit>& stack, const std::vector<uint32_t>& children,
                           const Context& ctx, bool topLevel) {
    for (auto it = children.rbegin(); it != children.rend(); ++it)
      stack.push_back({*it, ctx, topLevel});
  }

  void VisitOne(const Visit& v, std::vector<Visit>& stack) {
    const uint32_t idx = v.idx;
    const Context& parent = v.ctx;
    const XmlNode& n = nodes_[idx];
    const std::string_view tag = LocalName(n.name);
    if (tag == "text") return WarnOnce(warnedText_, "text is not plotted (convert it to paths)");
    if (tag == "style") return WarnOnce(warnedStyle_, "style sheets (<style>) are not applied");
    static constexpr std::string_view kContainers[] = {"svg", "g", "a", "switch", "use"};
    static constexpr std::string_view kShapes[] = {"path", "line",   "polyline", "polygon",
                                                   "rect", "circle", "ellipse"};
    const bool container =
        std::find(std::begin(kContainers), std::end(kContainers), tag) != std::end(kContainers);
    const bool shape = std::find(std::begin(kShapes), std::end(kShapes), tag) != std::end(kShapes);
    if (!container && !shape) return;  // defs, clipPath, mask, symbol, metadata, unknown

    Context ctx = parent;
    if (!ApplyStyle(n, ctx.style, parent)) return;
    ctx.ctm = parent.ctm * Transform(n);

    if (shape) return DrawShape(n, tag, ctx);
    if (tag == "svg" && idx != 0) {
      ctx.ctm = ctx.ctm * Affine::Translate(Length(n, "x", parent.viewport.x),
                                            Length(n, "y", parent.viewport.y));
      double w = Length(n, "width", parent.viewport.x, parent.viewport.x);
      double h = Length(n, "height", parent.viewport.y, parent.viewport.y);
      if (auto vb = ViewBox(n)) {
        if (w > 0 && h > 0) ctx.ctm = ctx.ctm * ViewBoxTransform(n, *vb, w, h);
        ctx.viewport = {(*vb)[2], (*vb)[3]};
      } else {
        ctx.viewport = {w, h};
      }
    }
    if (tag == "use") return Use(n, ctx, stack);
    if (tag == "g" && v.topLevel) {
      const XmlAttr* mode = n.Find("inkscape:groupmode");
      if (mode && mode->value == "layer") {
        const XmlAttr* label = n.Find("inkscape:label");
        if (!label) label = n.Find("id");
        ctx.layer = LayerIndex(label ? label->value
                                     : "layer " + std::to_string(drawing_.layers.size() + 1));
      }
    }
    if (tag == "switch") {
      for (uint32_t child : n.children) {
        const XmlNode& c = nodes_[child];
        if (LocalName(c.name) == "foreignObject" || c.Find("requiredExtensions")) continue;
        stack.push_back({child, ctx, false});
        break;
      }
      return;
    }
    PushChildren(stack, n.children, ctx, idx == 0);
  }

  void Use(const XmlNode& n, Context& ctx, std::vector<Visit>& stack) {
    const XmlAttr* href = n.Find("href");
    if (!href) href = n.Find("xlink:href");
    if (!href) return;
    std::string_view ref = Trim(href->value);
    auto it = ref.size() > 1 && ref[0] == '#' ? ids_.find(std::string(ref.substr(1))) : ids_.end();
    if (it == ids_.end())
      return WarnOnce(warnedUse_, "<use> of " + Quote(ref) +
                                      " skipped: only references within the file are read");
    if (++ctx.useDepth > kMaxUseDepth)
      Fail(n.line, "<use> references nest too deep (more than " + std::to_string(kMaxUseDepth) +
                       ": a reference cycle?)");
    if (++useCopies_ > options_.limits.maxUseCopies)
      FailLimit(Limit::UseCopies, n.line,
                "<use> makes more than the limit of " +
                    std::to_string(options_.limits.maxUseCopies) + " copies in all");
    ctx.ctm =
        ctx.ctm * Affine::Translate(Length(n, "x", ctx.viewport.x), Length(n, "y", ctx.viewport.y));
    const XmlNode& target = nodes_[it->second];
    if (LocalName(target.name) != "symbol") {
      stack.push_back({it->second, ctx, false});
      return;
    }
    if (!ApplyStyle(target, ctx.style, ctx)) return;
    if (auto vb = ViewBox(target)) {
      double w = Length(n, "width", ctx.viewport.x, 0), h = Length(n, "height", ctx.viewport.y, 0);
      if (w > 0 && h > 0) ctx.ctm = ctx.ctm * ViewBoxTransform(target, *vb, w, h);
      ctx.viewport = {(*vb)[2], (*vb)[3]};
    }
    PushChildren(stack, target.children, ctx, false);
  }

  // The outline of shape `n` into `sink`, in its user space.
  void Outline(const XmlNode& n, std::string_view tag, const Context& ctx,
               PolylineSink& sink) const {
    const glm::dvec2 vp = ctx.viewport;
    const double diag = glm::length(vp) / std::sqrt(2.0);
    if (tag == "path") {
      if (const XmlAttr* d = n.Find("d")) Path(n, *d, sink);
    } else if (tag == "line") {
      sink.MoveTo({Length(n, "x1", vp.x), Length(n, "y1", vp.y)});
      sink.LineTo({Length(n, "x2", vp.x), Length(n, "y2", vp.y)});
    } else if (tag == "polyline" || tag == "polygon") {
      if (const XmlAttr* a = n.Find("points")) {
        Scanner sc{a->value};
        bool first = true;
        while (!sc.AtEnd()) {
          glm::dvec2 p;
          if (!sc.Number(p.x)) FailIn(n, *a, sc.pos, "expected a number");
          if (!sc.Number(p.y)) FailIn(n, *a, sc.pos, "expected a y coordinate");
          if (first)
            sink.MoveTo(p);
          else
            sink.LineTo(p);
          first = false;
        }
        if (tag == "polygon") sink.Close();
      }
    } else if (tag == "rect") {
      const double x = Length(n, "x", vp.x), y = Length(n, "y", vp.y);
      const double w = Length(n, "width", vp.x), h = Length(n, "height", vp.y);
      if (!(w > 0 && h > 0)) return;
      std::optional<double> rx, ry;
      if (const XmlAttr* a = n.Find("rx"); a && Trim(a->value) != "auto")
        rx = Length(n, "rx", vp.x);
      if (const XmlAttr* a = n.Find("ry"); a && Trim(a->value) != "auto")
        ry = Length(n, "ry", vp.y);
      if (!rx) rx = ry;
      if (!ry) ry = rx;
      const double rxc = std::clamp(rx.value_or(0), 0.0, w / 2);
      const double ryc = std::clamp(ry.value_or(0), 0.0, h / 2);
      if (rxc > 0 && ryc > 0) {
        const bool straightX = w > 2 * rxc, straightY = h > 2 * ryc;
        sink.MoveTo({x + rxc, y});
        if (straightX) sink.LineTo({x + w - rxc, y});
        sink.ArcTo({x + w - rxc, y + ryc}, rxc, ryc, 0, -std::numbers::pi / 2, std::numbers::pi / 2,
                   {x + w, y + ryc});
        if (straightY) sink.LineTo({x + w, y + h - ryc});
        sink.ArcTo({x + w - rxc, y + h - ryc}, rxc, ryc, 0, 0, std::numbers::pi / 2,
                   {x + w - rxc, y + h});
        if (straightX) sink.LineTo({x + rxc, y + h});
        sink.ArcTo({x + rxc, y + h - ryc}, rxc, ryc, 0, std::numbers::pi / 2, std::numbers::pi / 2,
                   {x, y + h - ryc});
        if (straightY) sink.LineTo({x, y + ryc});
        sink.ArcTo({x + rxc, y + ryc}, rxc, ryc, 0, std::numbers::pi, std::numbers::pi / 2,
                   {x + rxc, y});
      } else {
        sink.MoveTo({x, y});
        sink.LineTo({x + w, y});
        sink.LineTo({x + w, y + h});
        sink.LineTo({x, y + h});
      }
      sink.Close();
    } else {  // circle, ellipse
      const glm::dvec2 c(Length(n, "cx", vp.x), Length(n, "cy", vp.y));
      double rx = 0, ry = 0;
      if (tag == "circle") {
        rx = ry = Length(n, "r", diag);
      } else {
        const XmlAttr* ax = n.Find("rx");
        const XmlAttr* ay = n.Find("ry");
        bool autoX = !ax || Trim(ax->value) == "auto", autoY = !ay || Trim(ay->value) == "auto";
        rx = autoX ? 0 : Length(n, "rx", vp.x);
        ry = autoY ? 0 : Length(n, "ry", vp.y);
        if (autoX) rx = ry;
        if (autoY) ry = rx;
      }
      if (!(rx > 0 && ry > 0)) return;
      sink.MoveTo(c + glm::dvec2(rx, 0));
      sink.ArcTo(c, rx, ry, 0, 0, 2 * std::numbers::pi, c + glm::dvec2(rx, 0));
      sink.Close();
    }
  }

  void DrawShape(const XmlNode& n, std::string_view tag, const Context& ctx) {
    if (ctx.style.strokeNone || ctx.style.hidden) return;
    PolylineSink sink(ctx.ctm, tol_,
                      options_.limits.maxPoints - static_cast<int64_t>(drawing_.pts.size()));
    try {
      Outline(n, tag, ctx, sink);
    } catch (const PolylineSink::OverBudget&) {
      FailLimit(Limit::Points, n.line,
                "the drawing passes the limit of " + std::to_string(options_.limits.maxPoints) +
                    " points");
    }
    std::vector<std::vector<glm::dvec2>>& lines = sink.Lines();
    if (lines.empty()) return;
    const float width =
        ctx.style.strokeWidth
            ? static_cast<float>(*ctx.style.strokeWidth * std::sqrt(std::abs(ctx.ctm.Det())))
            : static_cast<float>(options_.defaultWidthMm);
    const uint16_t layer =
        ctx.layer >= 0 ? static_cast<uint16_t>(ctx.layer) : LayerIndex("default");
    for (const std::vector<glm::dvec2>& line : lines) drawing_.Add(layer, line, width);
  }

  // Path data: every command, absolute and relative, with implicit repeats.
  void Path(const XmlNode& n, const XmlAttr& d, PolylineSink& sink) const {
    Scanner sc{d.value};
    glm::dvec2 cur(0), start(0), lastCubic(0), lastQuad(0);
    char cmd = 0, prev = 0;
    bool subpathOpen = false;
    while (!sc.AtEnd()) {
      const size_t at = sc.pos;
      if (IsAlpha(sc.Peek())) {
        cmd = sc.s[sc.pos++];
        if (std::string_view("MmLlHhVvCcSsQqTtAaZz").find(cmd) == std::string_view::npos)
          FailIn(n, d, at, std::string("unknown path command '") + cmd + "'");
      } else if (cmd == 0) {
        FailIn(n, d, at, "path data must begin with a moveto (M or m)");
      } else if (cmd == 'Z' || cmd == 'z') {
        FailIn(n, d, at, "a number after closepath");
      }
      if (prev == 0 && cmd != 'M' && cmd != 'm')
        FailIn(n, d, at, "path data must begin with a moveto (M or m)");
      const bool rel = cmd >= 'a';
      const char upper = static_cast<char>(rel ? cmd - 'a' + 'A' : cmd);
      const glm::dvec2 base = rel ? cur : glm::dvec2(0);
      auto number = [&]() {
        double v = 0;
        if (!sc.Number(v)) FailIn(n, d, sc.pos, std::string("expected a number for '") + cmd + "'");
        return v;
      };
      auto point = [&]() {
        double x = number();
        return base + glm::dvec2(x, number());
      };
      auto flag = [&]() {
        bool f = false;
        if (!sc.Flag(f)) FailIn(n, d, sc.pos, "expected an arc flag (0 or 1)");
        return f;
      };
      if (upper != 'M' && upper != 'Z' && !subpathOpen) {
        sink.MoveTo(cur);
        subpathOpen = true;
      }
      switch (upper) {
        case 'M':
          cur = start = point();
          sink.MoveTo(cur);
          subpathOpen = true;
          cmd = rel ? 'l' : 'L';  // further pairs are lines
          break;
        case 'L':
          cur = point();
          sink.LineTo(cur);
          break;
        case 'H':
          cur.x = base.x + number();
          sink.LineTo(cur);
          break;
        case 'V':
          cur.y = base.y + number();
          sink.LineTo(cur);
          break;
        case 'C': {
          glm::dvec2 c1 = point(), c2 = point(), p = point();
          sink.CubicTo(c1, c2, p, cur);
          lastCubic = c2;
          cur = p;
          break;
        }
        case 'S': {
          glm::dvec2 c1 = prev == 'C' || prev == 'S' ? 2.0 * cur - lastCubic : cur;
          glm::dvec2 c2 = point(), p = point();
          sink.CubicTo(c1, c2, p, cur);
          lastCubic = c2;
          cur = p;
          break;
        }
        case 'Q': {
          glm::dvec2 c = point(), p = point();
          sink.QuadTo(c, p, cur);
          lastQuad = c;
          cur = p;
          break;
        }
        case 'T': {
          glm::dvec2 c = prev == 'Q' || prev == 'T' ? 2.0 * cur - lastQuad : cur;
          glm::dvec2 p = point();
          sink.QuadTo(c, p, cur);
          lastQuad = c;
          cur = p;
          break;
        }
        case 'A': {
          double rx = number(), ry = number(), phi = number();
          bool large = flag(), sweep = flag();
          glm::dvec2 p = point();
          EndpointArc(sink, cur, rx, ry, phi, large, sweep, p);
          cur = p;
          break;
        }
        default:  // Z
          if (subpathOpen) sink.Close();
          subpathOpen = false;
          cur = start;
          break;
      }
      prev = upper;
    }
  }

  const std::vector<XmlNode>& nodes_;
  const std::string& name_;
  const SvgReadOptions& options_;
  double tol_ = 0.01;
  std::unordered_map<std::string, uint32_t> ids_;
  Drawing drawing_;
  bool warnedText_ = false, warnedStyle_ = false, warnedUse_ = false;
  int64_t useCopies_ = 0;
};

}  // namespace

Drawing ParseSvgDrawing(std::string_view text, const std::string& name,
                        const SvgReadOptions& options) {
  if (static_cast<int64_t>(text.size()) > options.limits.maxInputBytes)
    throw LimitExceeded(Limit::InputBytes, name + ": " + std::to_string(text.size()) +
                                               " bytes is over the input limit of " +
                                               std::to_string(options.limits.maxInputBytes) +
                                               " bytes");
  std::vector<XmlNode> nodes = XmlReader(text, name, options.limits).Parse();
  return SvgReader(nodes, name, options).Read();
}

Drawing ReadSvgDrawing(const std::string& path, const SvgReadOptions& options) {
  return ParseSvgDrawing(ReadFileLimited(path, options.limits.maxInputBytes), path, options);
}

}  // namespace penrelief::toolpath
