// One OpenGL 4.5 core context behind one interface, with two back ends: EGL
// surfaceless for headless runs (no display; Mesa llvmpipe or a real GPU) and
// GLFW for windows. Shared by the render preview and the simulator window.
// Include <epoxy/gl.h> (never another GL header) in code that draws.
#pragma once

#include <memory>
#include <string>

#include <epoxy/gl.h>

struct GLFWwindow;

namespace penrelief::gl {

class Context {
 public:
  virtual ~Context();
  // GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa".
  virtual std::string Renderer() const = 0;
  // The window, or null when headless.
  virtual GLFWwindow* Window();
  // Swaps the window's buffers; a no-op headless.
  virtual void Present();
  // Makes this context current on the calling thread.
  virtual void MakeCurrent() = 0;
};

// A surfaceless EGL context (EGL_PLATFORM_SURFACELESS_MESA), OpenGL 4.5 core,
// current on return. Draw into a Framebuffer. Throws a data Error (exit 1),
// one line naming what is missing and "--backend cpu" as the way out.
std::unique_ptr<Context> CreateHeadless();

struct WindowOptions {
  int width = 1280, height = 800;  // screen coordinates
  std::string title;
  bool visible = true;
};

// A GLFW window with an OpenGL 4.5 core context, current on return. Throws a
// data Error naming DISPLAY when there is no display, or the missing GL version.
std::unique_ptr<Context> CreateWindowContext(const WindowOptions& options);

// Throws a data Error unless the current context is at least OpenGL major.minor.
void RequireVersion(int major, int minor, const std::string& what);

}  // namespace penrelief::gl
