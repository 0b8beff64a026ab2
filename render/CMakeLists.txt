# The renderer, one library per stage, arrows one way:
# terrain <- mesh <- lines <- scene; render/gl beside them on the GL layer.
add_subdirectory(terrain)
add_subdirectory(mesh)
add_subdirectory(lines)
add_subdirectory(scene)
# Everything a scene needs to become a drawing (for app, bench and tests).
add_library(penrelief_render INTERFACE)
add_library(penrelief::render ALIAS penrelief_render)
target_link_libraries(penrelief_render INTERFACE penrelief::scene)
