// Writers for visible strokes (page coordinates): SVG for people and
// plotters' tools, a JSON dump for the toolpath stage, and a software
// anti-aliased PNG preview that is the same on every machine.
#pragma once

#include <string>

#include "core/png_io.h"
#include "render/lines/strokes.h"
#include "render/terrain/camera.h"

namespace penrelief::lines {

struct SvgParams {
  double widthStepPt =
      0.25;           // widths are quantized to this step; a polyline is cut where it changes
  std::string title;  // written as <title>
};

// SVG in page millimetres (viewBox), one Inkscape layer per stroke class
// (form lines below, silhouettes above), round caps and joins, one stroke
// width per polyline piece. Same strokes, same bytes.
std::string EncodeSvg(const StrokeSet& strokes, const SvgParams& params);

// {"page_mm": [w, h], "strokes": [{"class": ..., "points": [[x_mm, y_mm, width_pt], ...]}]},
// each width that of the segment starting at its point.
std::string EncodeStrokesJson(const StrokeSet& strokes);

// Black ink on white at `pxPerMm`: each segment a capsule with round caps at
// its own width, coverage from the exact distance to the segment
// (anti-aliased over one pixel), overlapping ink not darker.
Image RasterizeInk(const StrokeSet& strokes, int widthPx, int heightPx, double pxPerMm);

// The PNG preview of the page: the image's own resolution, scaled down if the
// page would exceed kMaxPreviewSide pixels on a side.
struct PreviewSize {
  int width, height;
  double pxPerMm;
};
constexpr int kMaxPreviewSide = 16384;
PreviewSize PreviewSizeFor(const terrain::Camera& camera);
// RasterizeInk of the whole page at PreviewSizeFor(camera).
Image RasterizePreview(const StrokeSet& strokes, const terrain::Camera& camera);

}  // namespace penrelief::lines
