# The virtual pen plotter: the firmware core on virtual hardware, its outputs,
# the machine-profile conversion and the pty endpoint.
add_library(penrelief_simulator STATIC
  machine_config.cc
  ink.cc
  outputs.cc
  plot_feed.cc
  pty_server.cc
  simulator.cc
  view_model.cc)
add_library(penrelief::simulator ALIAS penrelief_simulator)
target_include_directories(penrelief_simulator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(penrelief_simulator
  PUBLIC penrelief::firmware penrelief::core
  PRIVATE penrelief_warnings penrelief_sanitizers)
add_subdirectory(window)
