include(GoogleTest)

# The tests' own code compiles at -O1; the rooms they test keep the build
# type's optimisation. GoogleTest's macros at -O3 took half the build's time.
add_compile_options(-O1)
if(PENRELIEF_PCH)
  penrelief_pch_target(penrelief_test_pch GTest::gtest)
  target_precompile_headers(penrelief_test_pch PRIVATE ${penrelief_pch_headers} <gtest/gtest.h>)
endif()

add_subdirectory(support)

add_executable(penrelief_tests
  bspline_test.cc
  camera_test.cc
  config_test.cc
  scene_keys_test.cc
  contour_generator_test.cc
  skeleton_test.cc
  messages_test.cc
  dem_test.cc
  atomic_file_test.cc
  big_vector_test.cc
  data_dir_test.cc
  dem_ingest_test.cc
  dem_levels_test.cc
  graded_grid_test.cc
  farfield_test.cc
  golden_test.cc
  hachures_test.cc
  parallel_test.cc
  rivers_test.cc
  strokes_test.cc
  terrain_test.cc
  tessellate_test.cc)
target_link_libraries(penrelief_tests PRIVATE penrelief_test_util penrelief_drawing_compare
  GTest::gtest_main)
gtest_discover_tests(penrelief_tests DISCOVERY_MODE PRE_TEST)

# End-to-end: the real penrelief binary on real and damaged inputs.
add_executable(penrelief_cli_tests cli_test.cc cli_help_test.cc)
target_link_libraries(penrelief_cli_tests PRIVATE penrelief_test_util GTest::gtest_main)
add_dependencies(penrelief_cli_tests penrelief)
gtest_discover_tests(penrelief_cli_tests DISCOVERY_MODE PRE_TEST)
# The include arrows between rooms are the ones docs/ARCHITECTURE.md draws.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME rooms COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_rooms.py
  ${PROJECT_SOURCE_DIR})
add_test(NAME rooms_self_test COMMAND Python3::Interpreter
  ${PROJECT_SOURCE_DIR}/tools/check_rooms.py --self-test)
# A sender penrelief did not build in: a character-counting Python streamer
# against the served plotter, checked by the plotter's own report.
add_test(NAME senders_count_stream COMMAND Python3::Interpreter
  ${PROJECT_SOURCE_DIR}/tests/senders/count_stream.py --serve $<TARGET_FILE:penrelief>)
set_tests_properties(senders_count_stream PROPERTIES TIMEOUT 120)
# The docs name the commands, options and scene keys the code has, no more, no fewer.
add_test(NAME docs COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_docs.py
  $<TARGET_FILE:penrelief> ${PROJECT_SOURCE_DIR})
add_test(NAME docs_self_test COMMAND Python3::Interpreter
  ${PROJECT_SOURCE_DIR}/tools/check_docs.py $<TARGET_FILE:penrelief> ${PROJECT_SOURCE_DIR} --self-test)
# The golden test's comparison for any two drawings (see tests/golden/README.md).
add_executable(penrelief_compare_drawings compare_drawings_main.cc)
target_link_libraries(penrelief_compare_drawings PRIVATE penrelief_drawing_compare)
set_target_properties(penrelief_compare_drawings PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)  # no gtest
add_test(NAME compare_drawings_golden_with_itself COMMAND penrelief_compare_drawings
  ${PROJECT_SOURCE_DIR}/tests/golden/fig13_320x200.svg
  ${PROJECT_SOURCE_DIR}/tests/golden/fig13_320x200.svg)

add_subdirectory(toolpath_svg)
add_subdirectory(toolpath)
add_subdirectory(firmware)
add_subdirectory(drivers)
add_subdirectory(gl)
add_subdirectory(window)
add_subdirectory(packaging)
