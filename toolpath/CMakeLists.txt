find_package(pugixml CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
# Strokes to pen paths: placement, chaining, simplification, passes, order, G-code.
penrelief_add_library(toolpath
  SOURCES drawing.cc gcode.cc lines.cc order.cc passes.cc pens.cc strokes_json.cc svg_input.cc toolpath.cc
  PUBLIC penrelief::core penrelief::machine glm::glm
  PRIVATE pugixml::pugixml nlohmann_json::nlohmann_json)
