// SVG's presentation as the toolpath reads it: inherited stroke and
// visibility, lengths with their units, and the viewBox with
// preserveAspectRatio (SVG 1.1 sections 7 and 11).
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include <glm/glm.hpp>

#include "toolpath/svg_path.h"
#include "toolpath/svg_xml.h"

namespace penrelief::toolpath::svg {

constexpr double kMmPerPx = 25.4 / 96.0;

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

struct UnitLength {
  double value = 0;
  std::string_view unit;
};

// "12.5mm" as 12.5 and "mm"; none when it does not start with a number.
std::optional<UnitLength> SplitLength(std::string_view text);

// Millimetres per absolute unit ("" and px are 1/96 in), 0 for others.
double MmPerUnit(std::string_view unit);

// A presentation property: style="" wins over the attribute; "inherit" is none.
std::optional<Declared> Property(const XmlNode& n, std::string_view prop);

// A length in user units: a number with an optional unit; `percentOf` is 100%.
std::optional<double> ToUserUnits(std::string_view text, double percentOf);

// The length attribute `attr` of `n` in user units; `fallback` when absent.
double Length(const Source& src, const XmlNode& n, std::string_view attr, double percentOf,
              double fallback = 0);

// width/height of an <svg> in mm; none when absent or a percentage.
std::optional<double> PageLength(const Source& src, const XmlNode& n, std::string_view attr);

std::optional<std::array<double, 4>> ViewBox(const Source& src, const XmlNode& n);

// The viewBox onto a w x h viewport with preserveAspectRatio.
Affine ViewBoxTransform(const Source& src, const XmlNode& n, const std::array<double, 4>& vb,
                        double w, double h);

// The style of `n` given its parent's; false when display is none.
bool ApplyStyle(const Source& src, const XmlNode& n, Style& s, glm::dvec2 viewport);

}  // namespace penrelief::toolpath::svg
