// The renderer's stroke dump (render/lines/stroke_io.h EncodeStrokesJson) read back
// as a Drawing: one layer per stroke class, widths from points to millimetres.
#pragma once

#include <string>
#include <string_view>

#include "core/limits.h"
#include "toolpath/drawing.h"

namespace penrelief::toolpath {

// Throws a data Error naming the file, where in it (line, or the stroke and
// point) and what is wrong; refuses input past `limits` (depth, points, size).
Drawing ReadStrokesJson(const std::string& path, const InputLimits& limits = {});
Drawing ParseStrokesJson(std::string_view text, const std::string& name,
                         const InputLimits& limits = {});

}  // namespace penrelief::toolpath
