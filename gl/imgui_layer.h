// Dear ImGui on a GLFW window: the GLFW and OpenGL 3 back ends of ImGui's
// examples, set up once per window. ImGui's callbacks chain to any the window
// had before, so install the application's GLFW callbacks first.
#pragma once

struct GLFWwindow;

namespace penrelief::gl {

class ImGuiLayer {
 public:
  // Creates the ImGui context and both back ends for `window` (its context current).
  explicit ImGuiLayer(GLFWwindow* window);
  ~ImGuiLayer();
  ImGuiLayer(const ImGuiLayer&) = delete;
  ImGuiLayer& operator=(const ImGuiLayer&) = delete;
  // Starts a frame: call before any ImGui:: widget.
  void NewFrame();
  // Draws the frame's widgets into the current framebuffer.
  void Render();
  // Whether ImGui wants the mouse or keyboard this frame (so the app ignores them).
  bool WantsMouse() const;
  bool WantsKeyboard() const;
};

}  // namespace penrelief::gl
