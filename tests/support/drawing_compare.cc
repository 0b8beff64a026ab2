#include "tests/support/drawing_compare.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace penrelief::test {
namespace {

// Calls f(a, b, width) for each segment of the lines of `layer` (every layer when null).
template <typename F>
void ForEachSegment(const toolpath::Drawing& d, const std::string* layer, F&& f) {
  for (const toolpath::Drawing::Line& line : d.lines) {
    if (layer && d.layers[line.layer] != *layer) continue;
    for (uint32_t i = line.first + 1; i < line.first + line.count; ++i)
      f(d.pts[i - 1], d.pts[i], d.widthMm[i - 1]);
  }
}

}  // namespace

double LayerLengthMm(const toolpath::Drawing& d, const std::string& layer) {
  double length = 0.0;
  ForEachSegment(d, &layer,
                 [&](glm::dvec2 a, glm::dvec2 b, float) { length += glm::length(b - a); });
  return length;
}

double LayerInkMm2(const toolpath::Drawing& d, const std::string& layer) {
  double ink = 0.0;
  ForEachSegment(d, &layer,
                 [&](glm::dvec2 a, glm::dvec2 b, float w) { ink += glm::length(b - a) * w; });
  return ink;
}

std::vector<glm::dvec2> DrawingSamples(const toolpath::Drawing& d) {
  std::vector<glm::dvec2> out;
  ForEachSegment(d, nullptr, [&](glm::dvec2 a, glm::dvec2 b, float) {
    const int n = std::max(1, static_cast<int>(std::ceil(glm::length(b - a) / kCompareSampleMm)));
    for (int k = 0; k < n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
  });
  return out;
}

double MatchedShare(const std::vector<glm::dvec2>& from, const std::vector<glm::dvec2>& to) {
  auto cell = [](glm::dvec2 p) {
    return (static_cast<int64_t>(std::floor(p.x / kCompareNearMm)) << 32) ^
           static_cast<int64_t>(static_cast<uint32_t>(std::floor(p.y / kCompareNearMm)));
  };
  std::unordered_map<int64_t, std::vector<glm::dvec2>> grid;
  for (glm::dvec2 p : to) grid[cell(p)].push_back(p);
  size_t matched = 0;
  for (glm::dvec2 p : from) {
    bool hit = false;
    for (int dx = -1; dx <= 1 && !hit; ++dx)
      for (int dy = -1; dy <= 1 && !hit; ++dy) {
        auto it = grid.find(cell(p + glm::dvec2(dx, dy) * kCompareNearMm));
        if (it == grid.end()) continue;
        for (glm::dvec2 q : it->second)
          if (glm::length(p - q) <= kCompareNearMm) {
            hit = true;
            break;
          }
      }
    matched += hit;
  }
  return from.empty() ? 1.0 : static_cast<double>(matched) / static_cast<double>(from.size());
}

}  // namespace penrelief::test
