#include "toolpath/drawing.h"

namespace penrelief::toolpath {

void Drawing::Add(uint16_t layer, const std::vector<glm::dvec2>& points, float width) {
  if (points.size() < 2) return;
  Line line;
  line.first = static_cast<uint32_t>(pts.size());
  line.count = static_cast<uint32_t>(points.size());
  line.layer = layer;
  lines.push_back(line);
  pts.insert(pts.end(), points.begin(), points.end());
  widthMm.insert(widthMm.end(), points.size(), width);
}

size_t Drawing::SegmentCount() const {
  size_t n = 0;
  for (const Line& line : lines) n += line.count > 0 ? line.count - 1 : 0;
  return n;
}

}  // namespace penrelief::toolpath
