find_package(pugixml CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
# Strokes to pen paths: placement, chaining, simplification, passes, order, G-code.
penrelief_add_library(toolpath
  SOURCES chain.cc drawing.cc gcode.cc order.cc passes.cc placement.cc simplify.cc strokes_json.cc svg_input.cc svg_path.cc
          svg_style.cc svg_xml.cc toolpath.cc
  PUBLIC penrelief::core penrelief::machine glm::glm
  PRIVATE pugixml::pugixml nlohmann_json::nlohmann_json)
