#include "toolpath/svg_style.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/safe_text.h"

namespace penrelief::toolpath::svg {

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

std::optional<Declared> Property(const XmlNode& n, std::string_view prop) {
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
std::optional<double> ToUserUnits(std::string_view text, double percentOf) {
  std::optional<UnitLength> l = SplitLength(text);
  if (!l) return std::nullopt;
  if (l->unit.empty() || l->unit == "px") return l->value;
  if (l->unit == "%") return l->value / 100 * percentOf;
  const double mmPerUnit = MmPerUnit(l->unit);
  if (mmPerUnit == 0) return std::nullopt;
  return l->value * mmPerUnit / kMmPerPx;
}
double Length(const Source& src, const XmlNode& n, std::string_view attr, double percentOf,
              double fallback) {
  const XmlAttr* a = n.Find(attr);
  if (!a) return fallback;
  std::optional<double> v = ToUserUnits(a->value, percentOf);
  if (!v) src.FailIn(n, *a, 0, "bad length");
  return *v;
}

// width/height of an <svg> in mm; none when absent or a percentage.
std::optional<double> PageLength(const Source& src, const XmlNode& n, std::string_view attr) {
  const XmlAttr* a = n.Find(attr);
  if (!a) return std::nullopt;
  std::optional<UnitLength> l = SplitLength(a->value);
  if (!l) src.FailIn(n, *a, 0, "bad length");
  if (l->unit == "%") return std::nullopt;
  const double mmPerUnit = MmPerUnit(l->unit);
  if (mmPerUnit == 0) src.FailIn(n, *a, 0, "unknown unit " + Quote(l->unit));
  if (!(l->value > 0)) src.FailIn(n, *a, 0, "page size must be positive");
  return l->value * mmPerUnit;
}
std::optional<std::array<double, 4>> ViewBox(const Source& src, const XmlNode& n) {
  const XmlAttr* a = n.Find("viewBox");
  if (!a || Trim(a->value).empty()) return std::nullopt;
  Scanner sc{a->value};
  std::array<double, 4> vb{};
  for (double& v : vb)
    if (!sc.Number(v)) src.FailIn(n, *a, sc.pos, "expected four numbers");
  if (!sc.AtEnd()) src.FailIn(n, *a, sc.pos, "expected four numbers");
  if (!(vb[2] > 0 && vb[3] > 0)) src.FailIn(n, *a, 0, "width and height must be positive");
  return vb;
}
// The viewBox onto a w x h viewport with preserveAspectRatio.
Affine ViewBoxTransform(const Source& src, const XmlNode& n, const std::array<double, 4>& vb,
                        double w, double h) {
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
      src.FailIn(n, *a, 0, "unknown alignment");
    }
    std::string_view which = align.substr(at + 1, 3);
    if (which == "Min") return 0.0;
    if (which == "Mid") return 0.5;
    if (which == "Max") return 1.0;
    const XmlAttr* a = n.Find("preserveAspectRatio");
    src.FailIn(n, *a, 0, "unknown alignment");
  };
  double s = slice ? std::max(sx, sy) : std::min(sx, sy);
  return {s,
          0,
          0,
          s,
          -vb[0] * s + (w - vb[2] * s) * fraction('x'),
          -vb[1] * s + (h - vb[3] * s) * fraction('Y')};
}

// The style of `n` given its parent's; false when display is none.
bool ApplyStyle(const Source& src, const XmlNode& n, Style& s, glm::dvec2 viewport) {
  if (auto d = Property(n, "display"); d && d->value == "none") return false;
  if (auto v = Property(n, "visibility")) s.hidden = v->value == "hidden" || v->value == "collapse";
  if (auto v = Property(n, "stroke")) s.strokeNone = v->value == "none";
  if (auto v = Property(n, "stroke-width")) {
    std::optional<double> w = ToUserUnits(v->value, glm::length(viewport) / std::sqrt(2.0));
    if (!w || *w < 0) src.Fail(v->line, "<" + n.name + "> bad stroke-width " + Quote(v->value));
    s.strokeWidth = *w;
  }
  return true;
}

}  // namespace penrelief::toolpath::svg
