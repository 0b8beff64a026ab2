# SVG input of the toolpath stage. penrelief_svg_input is temporary: its two
# sources move into penrelief_toolpath, which this target then links instead.
add_library(penrelief_svg_input STATIC
  ${PROJECT_SOURCE_DIR}/toolpath/svg_input.cc
  ${PROJECT_SOURCE_DIR}/toolpath/drawing.cc)
target_link_libraries(penrelief_svg_input PUBLIC penrelief::core glm::glm penrelief_warnings
  penrelief_sanitizers)

add_executable(penrelief_svg_tests svg_input_test.cc)
target_link_libraries(penrelief_svg_tests PRIVATE penrelief_svg_input GTest::gtest_main)
target_compile_definitions(penrelief_svg_tests PRIVATE PENRELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(penrelief_svg_tests DISCOVERY_MODE PRE_TEST)
