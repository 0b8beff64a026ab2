// A drawing as the toolpath stage takes it: polylines on a page in
// millimetres (origin top-left, y down, as in SVG), each vertex with the ink
// width (mm) of the segment that starts there. It comes from the renderer's
// StrokeSet (or its JSON dump) or from any SVG of paths.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace penrelief::toolpath {

struct Drawing {
  struct Line {
    uint32_t first = 0;  // points [first, first + count)
    uint32_t count = 0;
    uint16_t layer = 0;  // index into layers
  };
  double pageWidthMm = 0.0;
  double pageHeightMm = 0.0;
  std::vector<std::string> layers;  // e.g. "silhouettes", "form-lines"
  std::vector<Line> lines;
  std::vector<glm::dvec2> pts;  // page mm
  std::vector<float> widthMm;   // per point: the width of the segment starting there

  // Appends a polyline with one width for all of it; fewer than 2 points is ignored.
  void Add(uint16_t layer, const std::vector<glm::dvec2>& points, float width);
  size_t SegmentCount() const;
};

}  // namespace penrelief::toolpath
