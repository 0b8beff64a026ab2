// The GL layer on real Mesa: headless context, programs, framebuffers, the
// embedded shaders, and the one-line errors.
#include <cstdlib>

#include <gtest/gtest.h>

#include "GlLayerShader.h"
#include "core/error.h"
#include "gl/framebuffer.h"
#include "gl/gpu_timer.h"
#include "gl/program.h"
#include "tests/support/gl_context.h"

namespace penrelief {
namespace {

TEST(GlLayer, HeadlessContextIsOpenGl45Core) {
  PENRELIEF_REQUIRE_GL();
  gl::Context* ctx = test::SharedHeadless(nullptr);
  EXPECT_EQ(ctx->Window(), nullptr);
  EXPECT_NE(ctx->Renderer().find("4.5"), std::string::npos) << ctx->Renderer();
  EXPECT_GE(epoxy_gl_version(), 45);
  EXPECT_NO_THROW(gl::RequireVersion(4, 5, "test"));
  EXPECT_THROW(gl::RequireVersion(9, 9, "test"), Error);
}

TEST(GlLayer, ReadPixelsPutsTheTopRowFirst) {
  PENRELIEF_REQUIRE_GL();
  gl::Framebuffer fb(8, 6);
  fb.Bind();
  glClearColor(1, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  // GL's window y runs up: the scissor box (0, 4)..(8, 6) is the top two rows.
  glEnable(GL_SCISSOR_TEST);
  glScissor(0, 4, 8, 2);
  glClearColor(0, 1, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);
  std::vector<uint8_t> px = fb.ReadPixelsRgba(0, 0, 8, 6);
  ASSERT_EQ(px.size(), 8u * 6u * 4u);
  for (int y = 0; y < 6; ++y) {
    const uint8_t* p = &px[static_cast<size_t>(y) * 8 * 4];
    EXPECT_EQ(p[0], y < 2 ? 0 : 255) << "row " << y;
    EXPECT_EQ(p[1], y < 2 ? 255 : 0) << "row " << y;
  }
  // A sub-rectangle from the top left.
  std::vector<uint8_t> sub = fb.ReadPixelsRgba(2, 1, 3, 2);
  EXPECT_EQ(sub[1], 255);          // row 1 is green
  EXPECT_EQ(sub[3 * 4 + 0], 255);  // row 2 is red
}

TEST(GlLayer, EmbeddedShadersDrawATexture) {
  PENRELIEF_REQUIRE_GL();
  gl::Program blit("blit", {{GL_VERTEX_SHADER, gl::GlLayerShader("blit.vert")},
                            {GL_FRAGMENT_SHADER, gl::GlLayerShader("blit.frag")}});
  // A 2 x 2 texture, uploaded bottom row first as GL expects, drawn 4 x 4.
  const uint8_t texels[] = {10, 0, 0, 255, 20, 0, 0, 255, 30, 0, 0, 255, 40, 0, 0, 255};
  GLuint tex = 0;
  glCreateTextures(GL_TEXTURE_2D, 1, &tex);
  glTextureStorage2D(tex, 1, GL_RGBA8, 2, 2);
  glTextureSubImage2D(tex, 0, 0, 0, 2, 2, GL_RGBA, GL_UNSIGNED_BYTE, texels);
  glTextureParameteri(tex, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(tex, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl::Framebuffer fb(4, 4, {.samples = 4});
  fb.Bind();
  GLuint vao = 0;
  glCreateVertexArrays(1, &vao);
  glBindVertexArray(vao);
  blit.Use();
  glBindTextureUnit(0, tex);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  std::vector<uint8_t> px = fb.ReadPixelsRgba(0, 0, 4, 4);
  EXPECT_EQ(px[0], 30);                // top left: the texture's top row, first texel
  EXPECT_EQ(px[3 * 4], 40);            // top right
  EXPECT_EQ(px[(3 * 4 + 0) * 4], 10);  // bottom left
  glDeleteVertexArrays(1, &vao);
  glDeleteTextures(1, &tex);
}

TEST(GlLayer, ShaderErrorNamesTheProgramAndStage) {
  PENRELIEF_REQUIRE_GL();
  try {
    gl::BuildProgram("broken", {{GL_VERTEX_SHADER, "#version 450 core\nvoid main() { oops; }\n"}});
    FAIL() << "a shader that does not compile was accepted";
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_EQ(e.exitCode(), 1);
    EXPECT_NE(m.find("shader broken (vertex)"), std::string::npos) << m;
    EXPECT_NE(m.find("--backend cpu"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(GlLayer, UnknownEmbeddedFileIsAnError) {
  EXPECT_THROW(gl::GlLayerShader("missing.frag"), Error);
}

TEST(GlLayer, TimerQueriesMeasureWork) {
  PENRELIEF_REQUIRE_GL();
  gl::Framebuffer fb(64, 64);
  fb.Bind();
  gl::GpuTimer timer;
  timer.Begin();
  glClear(GL_COLOR_BUFFER_BIT);
  timer.End();
  EXPECT_GE(timer.Seconds(), 0.0);
}

TEST(GlWindow, NoDisplayIsAOneLineErrorNamingDisplay) {
  const char* saved = std::getenv("DISPLAY");
  std::string keep = saved ? saved : "";
  unsetenv("DISPLAY");
  unsetenv("WAYLAND_DISPLAY");
  try {
    gl::CreateWindowContext({});
    FAIL() << "a window opened without a display";
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_EQ(e.exitCode(), 1);
    EXPECT_NE(m.find("DISPLAY"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  if (saved) setenv("DISPLAY", keep.c_str(), 1);
}

}  // namespace
}  // namespace penrelief
