#include "gl/context.h"

#include <cstdio>
#include <cstdlib>
#include <mutex>

#include <GLFW/glfw3.h>
#include <epoxy/egl.h>

#include "core/error.h"

namespace penrelief::gl {
namespace {

constexpr int kMajor = 4, kMinor = 5;
const char* kWayOut = "; use --backend cpu";

std::string RendererString() {
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(r ? r : "unknown renderer") + ", " + (v ? v : "unknown version");
}

class HeadlessContext final : public Context {
 public:
  HeadlessContext() {
    if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless"))
      ThrowData(std::string("EGL: the surfaceless platform (EGL_MESA_platform_surfaceless) is "
                            "missing, so there is no headless OpenGL") +
                kWayOut);
    display_ =
        eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (display_ == EGL_NO_DISPLAY || !eglInitialize(display_, &major, &minor))
      ThrowData(std::string("EGL: cannot initialise the surfaceless display") + kWayOut);
    if (!epoxy_has_egl_extension(display_, "EGL_KHR_surfaceless_context") ||
        !epoxy_has_egl_extension(display_, "EGL_KHR_no_config_context")) {
      eglTerminate(display_);
      ThrowData(std::string("EGL: surfaceless contexts without a config are not supported") +
                kWayOut);
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
      eglTerminate(display_);
      ThrowData(std::string("EGL: desktop OpenGL is not available") + kWayOut);
    }
    const EGLint attrs[] = {EGL_CONTEXT_MAJOR_VERSION,
                            kMajor,
                            EGL_CONTEXT_MINOR_VERSION,
                            kMinor,
                            EGL_CONTEXT_OPENGL_PROFILE_MASK,
                            EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                            EGL_NONE};
    context_ = eglCreateContext(display_, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attrs);
    if (context_ == EGL_NO_CONTEXT) {
      eglTerminate(display_);
      ThrowData(std::string("EGL: the driver gives no OpenGL 4.5 core context (too old)") +
                kWayOut);
    }
    MakeCurrent();
    RequireVersion(kMajor, kMinor, "the headless context");
  }
  ~HeadlessContext() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    eglTerminate(display_);
  }
  std::string Renderer() const override { return RendererString(); }
  void MakeCurrent() override {
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      ThrowData(std::string("EGL: cannot make the headless context current") + kWayOut);
  }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

// GLFW is process-wide: initialised once, for the process's lifetime.
std::string& GlfwLastError() {
  static std::string e;
  return e;
}

void InitGlfw() {
  static std::once_flag once;
  static bool ok = false;
  std::call_once(once, [] {
    glfwSetErrorCallback([](int, const char* msg) { GlfwLastError() = msg ? msg : ""; });
    ok = glfwInit() == GLFW_TRUE;
    if (ok) std::atexit(glfwTerminate);
  });
  if (!ok)
    ThrowData("GLFW: cannot open the display (" + GlfwLastError() +
              "); run under xvfb-run, or render headless with --backend gl or --backend cpu");
}

class WindowContext final : public Context {
 public:
  explicit WindowContext(const WindowOptions& o) {
    const char* display = std::getenv("DISPLAY");
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    if ((!display || !*display) && (!wayland || !*wayland))
      ThrowData(
          "no display: DISPLAY is not set; run under xvfb-run -a, or render headless with "
          "penrelief render --backend gl or --backend cpu");
    InitGlfw();
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, kMajor);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, kMinor);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_VISIBLE, o.visible ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_SAMPLES, 0);
    window_ = glfwCreateWindow(o.width, o.height, o.title.c_str(), nullptr, nullptr);
    if (!window_)
      ThrowData("GLFW: no OpenGL 4.5 core window (" + GlfwLastError() +
                "); the driver is too old or the display has no GL" + kWayOut);
    MakeCurrent();
    glfwSwapInterval(0);
    RequireVersion(kMajor, kMinor, "the window's context");
  }
  ~WindowContext() override { glfwDestroyWindow(window_); }
  std::string Renderer() const override { return RendererString(); }
  GLFWwindow* Window() override { return window_; }
  void Present() override { glfwSwapBuffers(window_); }
  void MakeCurrent() override { glfwMakeContextCurrent(window_); }

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace

Context::~Context() = default;
GLFWwindow* Context::Window() {
  return nullptr;
}
void Context::Present() {}

void RequireVersion(int major, int minor, const std::string& what) {
  int version = epoxy_gl_version();  // 10 * major + minor
  if (epoxy_is_desktop_gl() == 0 || version < 10 * major + minor)
    ThrowData(what + ": OpenGL " + std::to_string(major) + "." + std::to_string(minor) +
              " core is needed, the driver gives " + RendererString() + kWayOut);
}

std::unique_ptr<Context> CreateHeadless() {
  return std::make_unique<HeadlessContext>();
}

std::unique_ptr<Context> CreateWindowContext(const WindowOptions& options) {
  return std::make_unique<WindowContext>(options);
}

}  // namespace penrelief::gl
