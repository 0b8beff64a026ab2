#include "viewer/page_drawing.h"

#include "render/terrain/camera.h"

namespace penrelief::viewer {

toolpath::Drawing DrawingFromStrokes(const lines::StrokeSet& set) {
  toolpath::Drawing d;
  d.pageWidthMm = set.pageWidthMm;
  d.pageHeightMm = set.pageHeightMm;
  for (int c = 0; c < lines::kStrokeClassCount; ++c)
    d.layers.push_back(lines::StrokeClassName(static_cast<lines::StrokeClass>(c)));
  if (!set.HasPage()) return d;
  d.pts.reserve(set.page.size());
  d.widthMm.reserve(set.page.size());
  for (const lines::StrokeSet::Stroke& s : set.strokes) {
    if (s.count < 2) continue;
    d.lines.push_back({static_cast<uint32_t>(d.pts.size()), s.count, static_cast<uint16_t>(s.cls)});
    for (uint32_t k = s.first; k < s.first + s.count; ++k) {
      d.pts.push_back(set.page[k]);
      d.widthMm.push_back(static_cast<float>(set.widthPt[k] * terrain::kMmPerPt));
    }
  }
  return d;
}

}  // namespace penrelief::viewer
