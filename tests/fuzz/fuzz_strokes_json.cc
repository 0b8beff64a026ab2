// Fuzz target: the stroke dump reader (nlohmann-json's SAX parser underneath).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/error.h"
#include "toolpath/strokes_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    penrelief::toolpath::ParseStrokesJson(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
  } catch (const penrelief::Error&) {
  }
  return 0;
}
