// SVG input of the toolpath stage: the drawn geometry of an SVG file as
// polylines on its page (millimetres, origin top-left, y down).
//
// Read: path (every command, absolute and relative), line, polyline, polygon,
// rect (rounded too), circle, ellipse, nested svg, g/a/switch groups and use
// references; transforms composed down the tree; the page from width/height
// and viewBox with preserveAspectRatio. Curves and arcs become polylines whose
// chords stay within the flattening tolerance of the exact curve.
// Widths: stroke-width (attribute or style, inherited, in the element's user
// space) times sqrt|det| of its transform; the default width where none is set.
// Skipped: stroke="none", display:none, visibility:hidden, defs, clipPath,
// mask, symbol (except through use), marker, pattern, metadata, text (with a
// warning), image and unknown elements. Elements without a stroke attribute
// are drawn: a plotter draws outlines. Style sheets (<style>) are not applied.
// Layers: each top-level <g inkscape:groupmode="layer"> is one (its
// inkscape:label, else its id); everything else is in layer "default".
#pragma once

#include <string>
#include <string_view>

#include "core/limits.h"
#include "toolpath/drawing.h"

namespace penrelief::toolpath {

struct SvgReadOptions {
  double flattenToleranceMm = 0.01;  // largest chord deviation from a curve, page mm
  double defaultWidthMm = 0.3;       // ink width of elements without a stroke-width
  InputLimits limits;                // depth, <use> copies, points, file size
};

// Reads an SVG's drawn geometry as polylines on its page; errors are penrelief::Error (ThrowData)
// naming the file and what is wrong (line number where possible).
Drawing ReadSvgDrawing(const std::string& path, const SvgReadOptions& options = {});
// The same for SVG text in memory; `name` stands for the file in messages.
Drawing ParseSvgDrawing(std::string_view text, const std::string& name,
                        const SvgReadOptions& options = {});

}  // namespace penrelief::toolpath
