// Toolpath drawings for the tests: a blank page with layers, and the
// drawing's lines as plain polylines to compare.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "toolpath/drawing.h"

namespace penrelief::test {

// An empty page of `widthMm` x `heightMm` with the named layers.
inline toolpath::Drawing BlankPage(double widthMm, double heightMm,
                                   std::vector<std::string> layers = {}) {
  toolpath::Drawing d;
  d.pageWidthMm = widthMm;
  d.pageHeightMm = heightMm;
  d.layers = std::move(layers);
  return d;
}

// Each line's points, in order.
inline std::vector<std::vector<glm::dvec2>> PolylinesOf(const toolpath::Drawing& d) {
  std::vector<std::vector<glm::dvec2>> out;
  for (const toolpath::Drawing::Line& l : d.lines)
    out.emplace_back(d.pts.begin() + l.first, d.pts.begin() + l.first + l.count);
  return out;
}

}  // namespace penrelief::test
