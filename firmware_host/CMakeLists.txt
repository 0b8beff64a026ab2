# The firmware core: hardware-free, built without exceptions or RTTI to prove
# it would build for a microcontroller (no platform headers, no heap).
penrelief_add_library(firmware SOURCES estimate.cc executor.cc gcode.cc motion.cc protocol.cc report.cc
  system.cc)
target_compile_options(penrelief_firmware PRIVATE -fno-exceptions -fno-rtti)
set_target_properties(penrelief_firmware PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)  # built otherwise
