find_package(pugixml CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
add_library(penrelief_toolpath STATIC
  drawing.cc
  gcode.cc
  lines.cc
  order.cc
  passes.cc
  strokes_json.cc
  svg_input.cc
  toolpath.cc)
add_library(penrelief::toolpath ALIAS penrelief_toolpath)
target_include_directories(penrelief_toolpath PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(penrelief_toolpath
  PUBLIC penrelief::core glm::glm penrelief_warnings penrelief_sanitizers
  PRIVATE penrelief::simulator pugixml::pugixml nlohmann_json::nlohmann_json)
