// Fuzz target: the host's job parser (drivers/gcode_job), which checks a whole
// file against the machine profile before a byte is sent.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "drivers/gcode_job.h"
#include "machine/profile.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const penrelief::machine::MachineProfile machine = penrelief::machine::LoadMachine(
      std::string(PENRELIEF_SOURCE_DIR) + "/machines/grbl_servo_a4.toml");
  try {
    penrelief::drivers::ParseJob(std::string(reinterpret_cast<const char*>(data), size),
                                 "fuzz.gcode", machine);
  } catch (const penrelief::Error&) {
  }
  return 0;
}
