add_executable(penrelief_bench
  bench_bigdem.cc
  cli_run.cc
  bench_hachures.cc
  bench_farfield.cc
  bench_faults.cc
  bench_main.cc
  bench_render.cc
  bench_terrain.cc
  bench_toolpath.cc
  bench_window.cc
  bench_hostile.cc
  bench_pen.cc
  page.cc
  paper.cc
  table.cc)
target_link_libraries(penrelief_bench PRIVATE penrelief::render penrelief::toolpath penrelief::core GDAL::GDAL penrelief_warnings penrelief_sanitizers)
target_compile_definitions(penrelief_bench PRIVATE PENRELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PENRELIEF_BINARY="$<TARGET_FILE:penrelief>")
add_dependencies(penrelief_bench penrelief)
target_sources(penrelief_bench PRIVATE bench_gl.cc)
target_link_libraries(penrelief_bench PRIVATE penrelief::render_gl)
target_link_libraries(penrelief_bench PRIVATE penrelief::viewer penrelief::drivers)
