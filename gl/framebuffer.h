// An offscreen framebuffer: RGBA8 colour (optionally multisampled, resolved
// on read), and an optional 32-bit float depth texture.
#pragma once

#include <cstdint>
#include <vector>

#include <epoxy/gl.h>

namespace penrelief::gl {

struct FramebufferOptions {
  int samples = 0;    // 0 or 1: single-sampled; more: multisampled colour (and depth)
  bool depth = true;  // a GL_DEPTH_COMPONENT32F attachment
  bool color = true;  // an RGBA8 attachment
};

class Framebuffer {
 public:
  // Throws a data Error when the driver cannot make it complete.
  Framebuffer(int width, int height, const FramebufferOptions& options = {});
  ~Framebuffer();
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  // Binds for drawing and sets the viewport to the whole buffer.
  void Bind() const;
  GLuint id() const { return fbo_; }
  // Single-sampled textures (after Resolve when multisampled); 0 when absent.
  GLuint colorTexture() const { return resolvedColor_ ? resolvedColor_ : color_; }
  GLuint depthTexture() const { return depth_; }
  // Resolves multisampled colour into colorTexture(); a no-op otherwise.
  void Resolve() const;
  // RGBA bytes of the rectangle (x, y from the top left), top row first.
  std::vector<uint8_t> ReadPixelsRgba(int x, int y, int w, int h) const;
  // Depth values of the whole buffer, top row first (single-sampled only).
  std::vector<float> ReadDepth() const;

 private:
  int width_, height_, samples_;
  GLuint fbo_ = 0, color_ = 0, depth_ = 0;
  GLuint resolveFbo_ = 0, resolvedColor_ = 0;
};

// The current framebuffer's RGBA bytes of the rectangle (x, y from the top
// left of a buffer `bufferHeight` tall), top row first.
std::vector<uint8_t> ReadPixelsRgba(int x, int y, int w, int h, int bufferHeight);

}  // namespace penrelief::gl
