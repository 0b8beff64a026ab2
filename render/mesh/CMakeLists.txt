# View planning, tessellation, the occluder's depth raster and the TIN.
penrelief_add_library(mesh
  SOURCES block_layout.cc data_edge.cc delaunay.cc far_blocks.cc mesh_builder.cc mesh_metrics.cc
    occluder.cc ply.cc raster.cc surface_mesh.cc tessellate.cc tessellate_plan.cc
  PUBLIC penrelief::terrain
  PRIVATE CGAL::CGAL Threads::Threads)
# CGAL is header-heavy and confined to delaunay.cc; its warnings are not ours.
set_source_files_properties(delaunay.cc PROPERTIES COMPILE_OPTIONS "-Wno-float-conversion;-Wno-shadow;-Wno-pedantic")
