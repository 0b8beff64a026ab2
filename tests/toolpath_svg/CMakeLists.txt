# SVG input of the toolpath stage.
add_executable(penrelief_svg_tests svg_input_test.cc svg_limits_test.cc)
target_link_libraries(penrelief_svg_tests PRIVATE penrelief::toolpath GTest::gtest_main)
target_compile_definitions(penrelief_svg_tests PRIVATE PENRELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(penrelief_svg_tests DISCOVERY_MODE PRE_TEST)
