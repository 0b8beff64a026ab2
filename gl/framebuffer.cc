#include "gl/framebuffer.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "core/error.h"

namespace penrelief::gl {
namespace {

GLuint MakeTexture(GLenum target, int samples, GLenum format, int w, int h) {
  GLuint t = 0;
  glCreateTextures(target, 1, &t);
  if (target == GL_TEXTURE_2D_MULTISAMPLE) {
    glTextureStorage2DMultisample(t, samples, format, w, h, GL_TRUE);
  } else {
    glTextureStorage2D(t, 1, format, w, h);
    glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTextureParameteri(t, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  return t;
}

void CheckComplete(GLuint fbo, int w, int h) {
  if (glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    ThrowData("OpenGL: cannot make a " + std::to_string(w) + " x " + std::to_string(h) +
              " framebuffer; use --backend cpu");
}

void FlipRows(std::vector<uint8_t>& px, size_t rowBytes, int h) {
  std::vector<uint8_t> tmp(rowBytes);
  for (int y = 0; y < h / 2; ++y) {
    uint8_t* a = px.data() + static_cast<size_t>(y) * rowBytes;
    uint8_t* b = px.data() + static_cast<size_t>(h - 1 - y) * rowBytes;
    std::memcpy(tmp.data(), a, rowBytes);
    std::memcpy(a, b, rowBytes);
    std::memcpy(b, tmp.data(), rowBytes);
  }
}

}  // namespace

Framebuffer::Framebuffer(int width, int height, const FramebufferOptions& o)
    : width_(width), height_(height), samples_(o.samples > 1 ? o.samples : 0) {
  GLint maxSize = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxSize);
  if (width <= 0 || height <= 0 || width > maxSize || height > maxSize)
    ThrowData("OpenGL: a " + std::to_string(width) + " x " + std::to_string(height) +
              " framebuffer exceeds the driver's " + std::to_string(maxSize) +
              " limit; use --backend cpu");
  const GLenum target = samples_ ? GL_TEXTURE_2D_MULTISAMPLE : GL_TEXTURE_2D;
  glCreateFramebuffers(1, &fbo_);
  if (o.color) {
    color_ = MakeTexture(target, samples_, GL_RGBA8, width, height);
    glNamedFramebufferTexture(fbo_, GL_COLOR_ATTACHMENT0, color_, 0);
  } else {
    glNamedFramebufferDrawBuffer(fbo_, GL_NONE);
    glNamedFramebufferReadBuffer(fbo_, GL_NONE);
  }
  if (o.depth) {
    depth_ = MakeTexture(target, samples_, GL_DEPTH_COMPONENT32F, width, height);
    glNamedFramebufferTexture(fbo_, GL_DEPTH_ATTACHMENT, depth_, 0);
  }
  CheckComplete(fbo_, width, height);
  if (samples_ && o.color) {
    glCreateFramebuffers(1, &resolveFbo_);
    resolvedColor_ = MakeTexture(GL_TEXTURE_2D, 0, GL_RGBA8, width, height);
    glNamedFramebufferTexture(resolveFbo_, GL_COLOR_ATTACHMENT0, resolvedColor_, 0);
    CheckComplete(resolveFbo_, width, height);
  }
}

Framebuffer::~Framebuffer() {
  GLuint textures[] = {color_, depth_, resolvedColor_};
  for (GLuint t : textures)
    if (t) glDeleteTextures(1, &t);
  if (resolveFbo_) glDeleteFramebuffers(1, &resolveFbo_);
  glDeleteFramebuffers(1, &fbo_);
}

void Framebuffer::Bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, width_, height_);
}

void Framebuffer::Resolve() const {
  if (!resolveFbo_) return;
  glBlitNamedFramebuffer(fbo_, resolveFbo_, 0, 0, width_, height_, 0, 0, width_, height_,
                         GL_COLOR_BUFFER_BIT, GL_NEAREST);
}

std::vector<uint8_t> Framebuffer::ReadPixelsRgba(int x, int y, int w, int h) const {
  Resolve();
  GLint previous = 0;
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &previous);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, resolveFbo_ ? resolveFbo_ : fbo_);
  std::vector<uint8_t> px = gl::ReadPixelsRgba(x, y, w, h, height_);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(previous));
  return px;
}

std::vector<float> Framebuffer::ReadDepth() const {
  std::vector<float> d(static_cast<size_t>(width_) * height_);
  GLint previous = 0;
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &previous);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, width_, height_, GL_DEPTH_COMPONENT, GL_FLOAT, d.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(previous));
  // GL's rows run bottom to top.
  for (int y = 0; y < height_ / 2; ++y)
    std::swap_ranges(d.begin() + static_cast<ptrdiff_t>(y) * width_,
                     d.begin() + static_cast<ptrdiff_t>(y + 1) * width_,
                     d.begin() + static_cast<ptrdiff_t>(height_ - 1 - y) * width_);
  return d;
}

std::vector<uint8_t> ReadPixelsRgba(int x, int y, int w, int h, int bufferHeight) {
  std::vector<uint8_t> px(static_cast<size_t>(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(x, bufferHeight - y - h, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  FlipRows(px, static_cast<size_t>(w) * 4, h);
  return px;
}

}  // namespace penrelief::gl
