# The firmware core: hardware-free, built without exceptions or RTTI to prove
# it would build for a microcontroller (no platform headers, no heap).
add_library(penrelief_firmware STATIC
  estimate.cc
  firmware.cc
  gcode.cc
  motion.cc)
add_library(penrelief::firmware ALIAS penrelief_firmware)
target_include_directories(penrelief_firmware PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(penrelief_firmware PRIVATE -fno-exceptions -fno-rtti)
target_link_libraries(penrelief_firmware PRIVATE penrelief_warnings penrelief_sanitizers)
