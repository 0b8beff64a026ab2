// The drawing stages with the GL back end: the surface mask on the GPU (read
// back once, so the vector outputs come from ClipToVisible against what the
// GPU saw) and the ink preview drawn by the GPU's stroke quads.
#pragma once

#include <optional>
#include <string>

#include "core/png_io.h"
#include "render/scene/pipeline.h"

namespace penrelief::render_gl {

struct GlStageTimes {
  double plan = 0.0;        // PlanTessellation for the GPU's levels (CPU)
  double maskGpu = 0.0;     // tessellating and drawing the mask (timer query)
  double maskRead = 0.0;    // reading the mask back (wall clock)
  double strokesGpu = 0.0;  // the stroke quads for the ink preview (timer query)
  double inkRead = 0.0;     // reading the preview back (wall clock)
  size_t glPatches = 0;
  size_t segments = 0;
};

struct GlDrawing {
  lines::StrokeDrawing drawing;  // candidates, and visible pieces clipped against the GPU mask
  std::optional<Image> ink;      // the page as the GPU inked it, when asked for
  GlStageTimes gl;
};

// DrawStrokes with the GPU's mask, and optionally the GPU's ink preview (the
// size of RasterizePreview's). Needs a current OpenGL 4.5 context.
GlDrawing DrawStrokesGl(const scene::MeshJob& job, const mesh::TessellationParams& tessellation,
                        const lines::StyleParams& style, const lines::MaskParams& mask,
                        bool withInk);

}  // namespace penrelief::render_gl
