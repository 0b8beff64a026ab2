# The windows and what they draw from: the plot feed and view model, following
# a device, watching a plot, the simulator window, and the scene's preview
# window with its controller; GL through gl/ and render/gl/, kept out of the
# simulator core and the renderer's CPU stages, which stay GL-free.
penrelief_add_library(viewer
  SOURCES device_follow.cc frame_compare.cc page_drawing.cc plot_feed.cc plot_watch.cc
          plot_window.cc preview_window.cc view_model.cc
  PUBLIC penrelief::drivers penrelief::simulator penrelief::machine penrelief::gl
         penrelief::render_gl penrelief::toolpath)
penrelief_embed_files(penrelief_viewer SimWindowShader
  shaders/paper.vert shaders/paper.frag shaders/lines.vert shaders/lines.frag)
