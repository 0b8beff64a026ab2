# The renderer's GL half: the surface mask from tessellation shaders, strokes
# as anti-aliased quads tested against it. The CPU stages in render/ are the
# references every one of these is tested against; none of them includes GL.
penrelief_add_library(render_gl
  SOURCES mesh_depth.cc pipeline_gl.cc preview_model.cc strokes_gl.cc surface_mask.cc
  PUBLIC penrelief::render penrelief::gl)
penrelief_embed_files(penrelief_render_gl RenderGlShader
  shaders/surface.vert shaders/surface.tesc shaders/surface.tese shaders/surface_depth.frag shaders/strokes.vert shaders/strokes.frag shaders/page.frag shaders/farthest.frag shaders/mesh_depth.vert shaders/candidates.frag shaders/radii.comp)
