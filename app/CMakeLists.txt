# The penrelief command line: one thin file per subcommand over the libraries.
find_package(CLI11 CONFIG REQUIRED)
add_executable(penrelief
  cli.cc commands.cc main.cc mesh_cmd.cc plot_cmd.cc ports_cmd.cc preview_cmd.cc render_cmd.cc report.cc
  scene_cmd.cc simulate_cmd.cc toolpath_cmd.cc window_flags.cc)
target_link_libraries(penrelief PRIVATE
  penrelief::render penrelief::render_gl penrelief::toolpath penrelief::simulator
  penrelief::drivers penrelief::viewer penrelief::core CLI11::CLI11
  penrelief_warnings penrelief_sanitizers)
# --version names the commit; a header, so that a new commit rebuilds main.cc alone.
include(${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake)
penrelief_git_commit(PENRELIEF_COMMIT ${PROJECT_SOURCE_DIR})
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/app/version.h @ONLY)
target_include_directories(penrelief PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
