# The virtual pen plotter: the firmware core on virtual hardware, its outputs,
# the machine-profile conversion and the pty endpoint.
penrelief_add_library(simulator
  SOURCES ink.cc machine_config.cc outputs.cc pty_server.cc simulator.cc
  PUBLIC penrelief::firmware penrelief::machine penrelief::core)
