find_package(CLI11 CONFIG REQUIRED)
add_executable(penrelief
  main.cc
  cli.cc
  report.cc
  mesh_cmd.cc
  render_cmd.cc
  scene_cmd.cc
  toolpath_cmd.cc)
target_link_libraries(penrelief PRIVATE penrelief::render penrelief::toolpath penrelief::core CLI11::CLI11 penrelief_warnings penrelief_sanitizers)
target_compile_definitions(penrelief PRIVATE PENRELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PENRELIEF_VERSION="${PROJECT_VERSION}")
target_sources(penrelief PRIVATE simulate_cmd.cc)
target_link_libraries(penrelief PRIVATE penrelief::simulator)
target_sources(penrelief PRIVATE plot_cmd.cc ports_cmd.cc)
target_link_libraries(penrelief PRIVATE penrelief::drivers)
target_link_libraries(penrelief PRIVATE penrelief::render_gl)
target_sources(penrelief PRIVATE preview_cmd.cc)
target_link_libraries(penrelief PRIVATE penrelief::sim_window)
target_sources(penrelief PRIVATE window_flags.cc)
