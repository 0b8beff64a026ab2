# The penrelief command line: one thin file per subcommand over the libraries.
find_package(CLI11 CONFIG REQUIRED)
add_executable(penrelief
  cli.cc commands.cc main.cc mesh_cmd.cc plot_cmd.cc ports_cmd.cc preview_cmd.cc render_cmd.cc report.cc
  scene_cmd.cc simulate_cmd.cc toolpath_cmd.cc window_flags.cc)
target_link_libraries(penrelief PRIVATE
  penrelief::render penrelief::render_gl penrelief::toolpath penrelief::simulator
  penrelief::drivers penrelief::viewer penrelief::core CLI11::CLI11
  penrelief_warnings penrelief_sanitizers)
# mimalloc takes malloc for the whole process (GDAL, PROJ and sqlite too), its
# heap on 2 MiB pages: 4 KiB page faults cost about 8 us on the development VM,
# and glibc's heap took 1.7k of them a render. Not under the sanitizers, whose
# own allocator checks the heap.
find_package(mimalloc CONFIG)
if(mimalloc_FOUND AND NOT PENRELIEF_SANITIZE)
  target_link_libraries(penrelief PRIVATE mimalloc)
  target_compile_definitions(penrelief PRIVATE PENRELIEF_MIMALLOC=1)
elseif(NOT PENRELIEF_SANITIZE)
  message(STATUS "mimalloc not found (Debian: libmimalloc-dev): penrelief keeps glibc's malloc")
endif()
# --version names the commit; a header, so that a new commit rebuilds main.cc alone.
include(${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake)
penrelief_git_commit(PENRELIEF_COMMIT ${PROJECT_SOURCE_DIR})
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/app/version.h @ONLY)
target_include_directories(penrelief PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
