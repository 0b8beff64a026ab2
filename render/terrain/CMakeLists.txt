# DEM ingest (GDAL), units, voids, the control grid, the B-spline surface and
# the camera whose view decides what is modelled.
penrelief_add_library(terrain
  SOURCES bspline.cc camera.cc control_grid.cc dem.cc dem_levels.cc dem_vrt.cc graded_grid.cc terrain.cc vertical_units.cc void_fill.cc
  PUBLIC penrelief::core glm::glm
  PRIVATE GDAL::GDAL Threads::Threads)
