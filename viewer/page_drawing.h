// The rendered page as the toolpath's input: a StrokeSet's visible strokes,
// in page millimetres, as a Drawing with one layer per stroke class (the
// preview's E and render --machine).
#pragma once

#include "render/lines/strokes.h"
#include "toolpath/drawing.h"

namespace penrelief::viewer {

toolpath::Drawing DrawingFromStrokes(const lines::StrokeSet& set);

}  // namespace penrelief::viewer
