// Fuzz target: the scene loader (TOML, validated key by key).
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "render/scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    penrelief::scene::ParseScene(std::string(reinterpret_cast<const char*>(data), size),
                                 std::string(PENRELIEF_SOURCE_DIR) + "/scenes/fuzz.toml");
  } catch (const penrelief::Error&) {
  }
  return 0;
}
