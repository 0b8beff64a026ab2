// Writers for visible strokes (page coordinates): SVG for people and
// plotters' tools, a JSON dump for the toolpath stage, and a software
// anti-aliased PNG preview that is the same on every machine.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/png_io.h"
#include "render/lines/strokes.h"
#include "render/terrain/camera.h"

namespace penrelief::lines {

// One pen's layer of a drawing made for several pens.
struct SvgPen {
  std::string label;     // the Inkscape layer's name: "2 blue" (machine::LayerLabel)
  std::string color;     // its stroke: "#1f5fbf"
  unsigned classes = 0;  // bit c: it draws stroke class c
};

struct SvgParams {
  double widthStepPt = 0.25;  // widths are quantized to this step; a path is cut where it changes
  std::string title;          // written as <title>
  // The pens in drawing order; empty: the drawing is for one black pen.
  std::vector<SvgPen> pens;
};

// SVG in page millimetres (viewBox), one Inkscape layer per stroke class
// (form lines below, silhouettes above), round caps and joins, one stroke
// width per path. Same strokes, same bytes. With pens, one
// top-level layer per pen in drawing order, labelled and stroked as the pen
// (vpype and AxiDraw plot it as that pen's layer), its classes as sublayers.
std::string EncodeSvg(const StrokeSet& strokes, const SvgParams& params);
// The same SVG handed to `write` piece by piece in order, on the caller's
// thread, while the later pieces are still being made on the stage's
// threads: a file takes the first while the rest are encoded.
void WriteSvg(const StrokeSet& strokes, const SvgParams& params,
              const std::function<void(std::string_view)>& write);

// {"page_mm": [w, h], "strokes": [{"class": ..., "points": [[x_mm, y_mm, width_pt], ...]}]},
// each width that of the segment starting at its point.
std::string EncodeStrokesJson(const StrokeSet& strokes);

// Black ink on white at `pxPerMm`: each segment a capsule with round caps at
// its own width, coverage from the exact distance to the segment
// (anti-aliased over one pixel), overlapping ink not darker.
Image RasterizeInk(const StrokeSet& strokes, int widthPx, int heightPx, double pxPerMm);

// The coverage RasterizeInk draws (0 paper .. 1 ink per pixel, row 0 at the
// top) of the strokes of the classes in `classes` (bit c for class c).
std::vector<float> InkCover(const StrokeSet& strokes, unsigned classes, int widthPx, int heightPx,
                            double pxPerMm);

// The pens' inks in colour (RGB): each pen's coverage as RasterizeInk's, and
// where inks overlap their colours multiply, as transparent inks filter the light.
Image RasterizePens(const StrokeSet& strokes, const std::vector<SvgPen>& pens, int widthPx,
                    int heightPx, double pxPerMm);

// The PNG preview of the page: the image's own resolution, scaled down if the
// page would exceed kMaxPreviewSide pixels on a side.
struct PreviewSize {
  int width, height;
  double pxPerMm;
};
constexpr int kMaxPreviewSide = 16384;
PreviewSize PreviewSizeFor(const terrain::Camera& camera);
// RasterizeInk of the whole page at PreviewSizeFor(camera); with pens, RasterizePens.
Image RasterizePreview(const StrokeSet& strokes, const terrain::Camera& camera,
                       const std::vector<SvgPen>& pens = {});

}  // namespace penrelief::lines
