# The GL layer shared by the render preview and the simulator window: one
# context interface (EGL surfaceless headless, GLFW windows), programs from
# embedded shaders, offscreen framebuffers, timer queries, Dear ImGui.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET GLOBAL epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET GLOBAL egl)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET GLOBAL glfw3)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET GLOBAL imgui)
include(embed.cmake)

# Debian ships libimgui.a but its GLFW and OpenGL 3 back ends only as example sources.
set(PENRELIEF_IMGUI_BACKENDS "/usr/share/doc/libimgui-dev/examples/backends" CACHE PATH
    "Folder holding imgui_impl_glfw.cpp and imgui_impl_opengl3.cpp")
foreach(f imgui_impl_glfw.cpp imgui_impl_opengl3.cpp)
  if(NOT EXISTS "${PENRELIEF_IMGUI_BACKENDS}/${f}")
    message(FATAL_ERROR "Dear ImGui back end ${PENRELIEF_IMGUI_BACKENDS}/${f} is missing (Debian libimgui-dev)")
  endif()
endforeach()

penrelief_add_library(gl
  SOURCES context.cc framebuffer.cc imgui_layer.cc program.cc
          "${PENRELIEF_IMGUI_BACKENDS}/imgui_impl_glfw.cpp"
          "${PENRELIEF_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp"
  PUBLIC penrelief::core PkgConfig::EPOXY PkgConfig::EGL PkgConfig::GLFW PkgConfig::IMGUI)
target_include_directories(penrelief_gl PUBLIC /usr/include/imgui/backends)
# ImGui's back ends are not ours: no project warnings, and GL through epoxy.
set_source_files_properties(
  "${PENRELIEF_IMGUI_BACKENDS}/imgui_impl_glfw.cpp"
  "${PENRELIEF_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp"
  PROPERTIES COMPILE_OPTIONS "-w;-include;epoxy/gl.h"
             COMPILE_DEFINITIONS "IMGUI_IMPL_OPENGL_LOADER_CUSTOM")
penrelief_embed_files(penrelief_gl GlLayerShader shaders/blit.vert shaders/blit.frag)
# GL comes from epoxy alone: GLFW's header must not pull in GL/gl.h.
target_compile_definitions(penrelief_gl PUBLIC GLFW_INCLUDE_NONE)
