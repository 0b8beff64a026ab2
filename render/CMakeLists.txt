add_library(penrelief_render STATIC
  bspline.cc
  camera.cc
  contour_generator.cc
  delaunay.cc
  dem.cc
  mask_compare.cc
  fall_lines.cc
  hachure_stage.cc
  hachures.cc
  machine_view.cc
  mesh_metrics.cc
  pipeline.cc
  stroke_io.cc
  strokes.cc
  visibility.cc
  ply.cc
  raster.cc
  scene.cc
  scene_toml.cc
  skeleton.cc
  starter_scene.cc
  surface_mesh.cc
  terrain.cc
  tessellate.cc
  vertical_units.cc
  view_placement.cc
  void_fill.cc)
add_library(penrelief::render ALIAS penrelief_render)
target_include_directories(penrelief_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(penrelief_render
  PUBLIC penrelief::core glm::glm penrelief_warnings penrelief_sanitizers
  PRIVATE GDAL::GDAL CGAL::CGAL Threads::Threads)
# CGAL is header-heavy and confined to delaunay.cc; its warnings are not ours.
set_source_files_properties(delaunay.cc PROPERTIES COMPILE_OPTIONS "-Wno-float-conversion;-Wno-shadow;-Wno-pedantic")
