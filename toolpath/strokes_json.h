// The renderer's stroke dump (render/stroke_io.h EncodeStrokesJson) read back
// as a Drawing: one layer per stroke class, widths from points to millimetres.
#pragma once

#include <string>
#include <string_view>

#include "toolpath/drawing.h"

namespace penrelief {

// Throws a data Error naming the file, line and what is wrong.
Drawing ReadStrokesJson(const std::string& path);
Drawing ParseStrokesJson(std::string_view text, const std::string& name);

}  // namespace penrelief
