# Fixtures the tests share: source paths, scratch folders, synthetic DEMs and
# views, the real binary and a served plotter in child processes, plot jobs,
# penrelief's SVG read back, and the headless GL context.
add_library(penrelief_test_util STATIC jobs.cc served.cc svg_reader.cc terrain_fixtures.cc test_util.cc)
target_link_libraries(penrelief_test_util PUBLIC penrelief::render penrelief::toolpath GTest::gtest GDAL::GDAL penrelief_warnings penrelief_sanitizers)
target_compile_definitions(penrelief_test_util PUBLIC
  PENRELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PENRELIEF_BINARY="$<TARGET_FILE:penrelief>")

# The comparison a drawing that moves is judged by, apart: the golden test
# and penrelief_compare_drawings share it.
add_library(penrelief_drawing_compare STATIC drawing_compare.cc)
target_link_libraries(penrelief_drawing_compare PUBLIC penrelief::toolpath penrelief_warnings
  penrelief_sanitizers)
set_target_properties(penrelief_drawing_compare PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)  # no gtest

# The headless GL context, apart: the GL-free tests do not link GL.
add_library(penrelief_gl_test_util STATIC gl_context.cc)
target_link_libraries(penrelief_gl_test_util PUBLIC penrelief::gl GTest::gtest penrelief_warnings penrelief_sanitizers)
