# Firmware core, planner, estimate and the virtual plotter.
add_executable(penrelief_firmware_tests
  firmware_test.cc
  simulator_test.cc)
target_link_libraries(penrelief_firmware_tests PRIVATE penrelief::firmware penrelief::simulator
  GTest::gtest_main penrelief_warnings penrelief_sanitizers)
gtest_discover_tests(penrelief_firmware_tests DISCOVERY_MODE PRE_TEST)
