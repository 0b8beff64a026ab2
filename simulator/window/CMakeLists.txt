# The simulator window: GL (through gl/) kept out of the simulator core, which
# stays GL-free; it shows the simulator's plot or follows a device's.
add_library(penrelief_sim_window STATIC frame_compare.cc plot_window.cc)
add_library(penrelief::sim_window ALIAS penrelief_sim_window)
target_link_libraries(penrelief_sim_window
  PUBLIC penrelief::drivers penrelief::simulator penrelief::gl
  PRIVATE penrelief_warnings penrelief_sanitizers)
penrelief_embed_files(penrelief_sim_window SimWindowShader
  shaders/paper.vert shaders/paper.frag shaders/lines.vert shaders/lines.frag)
