// Fuzz target: the SVG reader of the toolpath stage (pugixml underneath), with
// limits small enough that a run stays fast.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/error.h"
#include "toolpath/svg_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  penrelief::toolpath::SvgReadOptions options;
  options.limits.maxPoints = 200000;
  options.limits.maxUseCopies = 2000;
  options.flattenToleranceMm = 0.05;
  try {
    penrelief::toolpath::ParseSvgDrawing(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.svg", options);
  } catch (const penrelief::Error&) {
  }
  return 0;
}
