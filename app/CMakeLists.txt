# The penrelief command line: one thin file per subcommand over the libraries.
find_package(CLI11 CONFIG REQUIRED)
add_executable(penrelief
  cli.cc main.cc mesh_cmd.cc plot_cmd.cc ports_cmd.cc preview_cmd.cc render_cmd.cc report.cc
  scene_cmd.cc simulate_cmd.cc toolpath_cmd.cc window_flags.cc)
target_link_libraries(penrelief PRIVATE
  penrelief::render penrelief::render_gl penrelief::toolpath penrelief::simulator
  penrelief::drivers penrelief::viewer penrelief::core CLI11::CLI11
  penrelief_warnings penrelief_sanitizers)
target_compile_definitions(penrelief PRIVATE PENRELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PENRELIEF_VERSION="${PROJECT_VERSION}")
