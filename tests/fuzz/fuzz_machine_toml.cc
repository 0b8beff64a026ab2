// Fuzz target: the machine profile loader (TOML, validated key by key). It
// reads files only, so each input goes through a file of this process's own.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "core/error.h"
#include "machine/profile.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path =
      "/tmp/penrelief_fuzz_machine_" + std::to_string(getpid()) + ".toml";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    penrelief::machine::LoadMachine(path);
  } catch (const penrelief::Error&) {
  }
  return 0;
}
