# Firmware core, planner, estimate and the virtual plotter; the simulate
# command end to end.
add_executable(penrelief_firmware_tests
  firmware_test.cc
  numbers_test.cc
  simulate_cli_test.cc
  simulator_test.cc)
target_link_libraries(penrelief_firmware_tests PRIVATE penrelief::firmware penrelief::simulator
  penrelief_test_util GTest::gtest_main penrelief_warnings penrelief_sanitizers)
add_dependencies(penrelief_firmware_tests penrelief)
gtest_discover_tests(penrelief_firmware_tests DISCOVERY_MODE PRE_TEST)
