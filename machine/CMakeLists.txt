# The machine a profile describes: the profile, parsed once; the firmware it
# boots and the one job time estimate on it; the G-code header naming it.
penrelief_add_library(machine
  SOURCES estimate.cc gcode_header.cc profile.cc
  PUBLIC penrelief::core penrelief::firmware
  PRIVATE tomlplusplus::tomlplusplus)
