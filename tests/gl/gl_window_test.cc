// The GLFW window back end and the Dear ImGui layer, run under xvfb-run.
#include <cstdlib>

#include <GLFW/glfw3.h>
#include <gtest/gtest.h>
#include <imgui.h>

#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/imgui_layer.h"

namespace penrelief {
namespace {

TEST(GlWindow, WindowDrawsImGuiAndReadsBack) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run this test under xvfb-run -a";
  std::unique_ptr<gl::Context> ctx = gl::CreateWindowContext({320, 200, "penrelief test", true});
  ASSERT_NE(ctx->Window(), nullptr);
  EXPECT_NE(ctx->Renderer().find("4.5"), std::string::npos) << ctx->Renderer();
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(ctx->Window(), &fw, &fh);
  ASSERT_GT(fw, 0);
  gl::ImGuiLayer ui(ctx->Window());
  std::vector<uint8_t> px;
  for (int frame = 0; frame < 3; ++frame) {
    glfwPollEvents();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, fw, fh);
    glClearColor(1, 1, 1, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    ui.NewFrame();
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(200, 100));
    ImGui::Begin("panel");
    ImGui::Text("hello");
    ImGui::End();
    ui.Render();
    px = gl::ReadPixelsRgba(0, 0, fw, fh, fh);
    ctx->Present();
  }
  // The panel (ImGui's light style: not pure white) covers the top left, the rest stays white.
  size_t tl = (static_cast<size_t>(50) * fw + 50) * 4,
         br = (static_cast<size_t>(fh - 5) * fw + fw - 5) * 4;
  EXPECT_NE(px[tl] + px[tl + 1] + px[tl + 2], 3 * 255);
  EXPECT_EQ(px[br], 255);
  EXPECT_EQ(px[br + 1], 255);
}

}  // namespace
}  // namespace penrelief
