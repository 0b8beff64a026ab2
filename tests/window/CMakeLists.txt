# The viewer: its GL-free side (feed, ink pyramid, device follower,
# controls) on the virtual clock, and the binary's window under xvfb-run.
find_package(PkgConfig REQUIRED)
pkg_check_modules(X11 REQUIRED IMPORTED_TARGET x11)
add_executable(penrelief_view_tests view_test.cc)
target_link_libraries(penrelief_view_tests PRIVATE penrelief::viewer penrelief_test_util
  GTest::gtest_main penrelief_warnings penrelief_sanitizers)
gtest_discover_tests(penrelief_view_tests DISCOVERY_MODE PRE_TEST)

find_program(PENRELIEF_XVFB_RUN xvfb-run REQUIRED)
add_executable(penrelief_window_tests window_cli_test.cc)
target_link_libraries(penrelief_window_tests PRIVATE penrelief::viewer penrelief_test_util
  PkgConfig::X11 GTest::gtest_main penrelief_warnings penrelief_sanitizers util)
target_compile_definitions(penrelief_window_tests PRIVATE PENRELIEF_BINARY="$<TARGET_FILE:penrelief>")
add_dependencies(penrelief_window_tests penrelief)
add_test(NAME sim_window COMMAND ${PENRELIEF_XVFB_RUN} -a $<TARGET_FILE:penrelief_window_tests>)
