# Scene files and their keys, starter scenes, view placement, the machine's
# view of a scene, and the pipeline that runs the stages in order.
penrelief_add_library(scene
  SOURCES machine_view.cc pipeline.cc scene.cc scene_keys.cc scene_toml.cc starter_scene.cc view_placement.cc
  PUBLIC penrelief::lines penrelief::machine
  PRIVATE tomlplusplus::tomlplusplus)
