# GL tests on real Mesa: headless through EGL surfaceless, windows under xvfb-run.
add_executable(penrelief_gl_tests gl_layer_test.cc)
target_link_libraries(penrelief_gl_tests PRIVATE penrelief_gl_test_util GTest::gtest_main)
target_include_directories(penrelief_gl_tests PRIVATE "${PROJECT_BINARY_DIR}/gl/embedded")
gtest_discover_tests(penrelief_gl_tests DISCOVERY_MODE PRE_TEST)

find_program(PENRELIEF_XVFB_RUN xvfb-run REQUIRED)
add_executable(penrelief_gl_window_tests gl_window_test.cc)
target_link_libraries(penrelief_gl_window_tests PRIVATE penrelief::gl GTest::gtest_main penrelief_warnings penrelief_sanitizers)
add_test(NAME gl_window COMMAND ${PENRELIEF_XVFB_RUN} -a $<TARGET_FILE:penrelief_gl_window_tests>)

add_executable(penrelief_gl_render_tests gl_mask_test.cc gl_render_test.cc)
add_dependencies(penrelief_gl_render_tests penrelief)
target_link_libraries(penrelief_gl_render_tests PRIVATE penrelief_gl_test_util penrelief::render_gl penrelief_test_util GTest::gtest_main)
gtest_discover_tests(penrelief_gl_render_tests DISCOVERY_MODE PRE_TEST)

# penrelief preview through the real binary, under Xvfb.
add_executable(penrelief_preview_tests preview_test.cc)
target_link_libraries(penrelief_preview_tests PRIVATE penrelief::render penrelief_test_util GTest::gtest_main)
add_dependencies(penrelief_preview_tests penrelief)
add_test(NAME preview COMMAND ${PENRELIEF_XVFB_RUN} -a $<TARGET_FILE:penrelief_preview_tests>)
