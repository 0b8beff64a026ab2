add_library(penrelief_core STATIC
  atomic_file.cc
  big_vector.cc
  config.cc
  json.cc
  limits.cc
  machine.cc
  png_io.cc)
add_library(penrelief::core ALIAS penrelief_core)
target_include_directories(penrelief_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(penrelief_core
  PUBLIC penrelief_warnings penrelief_sanitizers
  PRIVATE tomlplusplus::tomlplusplus PNG::PNG)
target_compile_definitions(penrelief_core PRIVATE PENRELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
