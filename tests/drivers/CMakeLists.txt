find_package(pugixml CONFIG REQUIRED)
# Driver tests: transports, discovery, GRBL streaming, journal and resume, on
# the simulator (virtual time, sim::Faults), through real ptys, and the
# penrelief binary's plot and ports commands.
add_executable(penrelief_drivers_tests
  arcs_test.cc
  alarm_line_test.cc
  cli_test.cc
  numbers_test.cc
  pens_test.cc
  preflight_test.cc
  served_test.cc
  sim_test.cc
  stream_test.cc
  units_test.cc)
target_link_libraries(penrelief_drivers_tests PRIVATE
  penrelief::drivers penrelief::toolpath pugixml::pugixml penrelief_test_util GTest::gtest_main penrelief_warnings penrelief_sanitizers util)
target_compile_definitions(penrelief_drivers_tests PRIVATE
  PENRELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PENRELIEF_BINARY="$<TARGET_FILE:penrelief>")
add_dependencies(penrelief_drivers_tests penrelief)
gtest_discover_tests(penrelief_drivers_tests DISCOVERY_MODE PRE_TEST)
