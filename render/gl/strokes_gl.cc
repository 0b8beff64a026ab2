#include "render/gl/strokes_gl.h"

#include <algorithm>

#include "GlLayerShader.h"
#include "RenderGlShader.h"
#include "gl/gpu_timer.h"
#include "render/raster.h"

namespace penrelief {

std::vector<GlSegment> GlSegmentsOf(const StrokeSet& strokes, const Camera& camera,
                                    const InkView& view) {
  std::vector<GlSegment> out;
  out.reserve(strokes.world.size());
  const double pxPerPt = kMmPerPt * view.pxPerMm;
  auto toOutput = [&](glm::dvec2 px) {
    return view.offsetPx + camera.PageFromScreen(px) * view.pxPerMm;
  };
  for (const StrokeSet::Stroke& s : strokes.strokes) {
    ScreenPoint pb = camera.Project(strokes.world[s.first]);
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i) {
      const ScreenPoint pa = pb;
      pb = camera.Project(strokes.world[i + 1]);
      if (!(pa.depth > camera.nearM() && pb.depth > camera.nearM())) continue;
      const glm::dvec2 oa = toOutput(pa.px), ob = toOutput(pb.px);
      GlSegment g;
      g.ends = glm::vec4(oa.x, oa.y, ob.x, ob.y);
      g.image = glm::vec4(pa.px.x, pa.px.y, pb.px.x, pb.px.y);
      g.depth = glm::vec4(1.0 / pa.depth, 1.0 / pb.depth, 0.5 * strokes.widthPt[i] * pxPerPt, 0.0);
      out.push_back(g);
    }
  }
  return out;
}

std::vector<GlSegment> GlRestyleSegmentsOf(const DrainageEdges& edges, const StrokeSet& silhouettes,
                                           const Camera& camera, const InkView& view) {
  std::vector<GlSegment> out = GlSegmentsOf(silhouettes, camera, view);
  for (GlSegment& g : out) g.normalKind.w = kSilhouetteWidth;
  out.reserve(out.size() + edges.from.size());
  auto toOutput = [&](glm::dvec2 px) {
    return view.offsetPx + camera.PageFromScreen(px) * view.pxPerMm;
  };
  for (size_t i = 0; i < edges.from.size(); ++i) {
    const ScreenPoint pa = camera.Project(edges.from[i]), pb = camera.Project(edges.to[i]);
    if (!(pa.depth > camera.nearM() && pb.depth > camera.nearM())) continue;
    const glm::dvec2 oa = toOutput(pa.px), ob = toOutput(pb.px);
    GlSegment g;
    g.ends = glm::vec4(oa.x, oa.y, ob.x, ob.y);
    g.image = glm::vec4(pa.px.x, pa.px.y, pb.px.x, pb.px.y);
    g.depth = glm::vec4(1.0 / pa.depth, 1.0 / pb.depth, 0.0, 0.0);
    g.normalKind = glm::vec4(edges.normal[i], kFormLineWidth);
    out.push_back(g);
  }
  return out;
}

GlStrokes::GlStrokes()
    : program_("strokes", {{GL_VERTEX_SHADER, gl::RenderGlShader("strokes.vert")},
                           {GL_FRAGMENT_SHADER, gl::RenderGlShader("strokes.frag")}}),
      farthestProgram_("farthest 3 x 3",
                       {{GL_VERTEX_SHADER, gl::GlLayerShader("blit.vert")},
                        {GL_FRAGMENT_SHADER, gl::RenderGlShader("farthest.frag")}}) {
  static_assert(sizeof(GlSegment) == 64, "GlSegment must match strokes.vert's std430 layout");
  glCreateVertexArrays(1, &vao_);
  glCreateBuffers(1, &vbo_);
  GLfloat range[2] = {1.0f, 1.0f};
  glGetFloatv(GL_POINT_SIZE_RANGE, range);
  maxPointSize_ = range[1];
}

GlStrokes::~GlStrokes() {
  glDeleteBuffers(1, &vbo_);
  glDeleteVertexArrays(1, &vao_);
}

void GlStrokes::Upload(std::vector<GlSegment> segments, const InkView& view) {
  auto asPoint = [&](const GlSegment& g) {
    const glm::vec2 a(g.ends.x, g.ends.y), b(g.ends.z, g.ends.w), c = 0.5f * (a + b);
    const glm::vec2 span = glm::abs(b - a);
    return span.x <= kPointSpanPx && span.y <= kPointSpanPx && c.x >= 0.0f && c.y >= 0.0f &&
           c.x < static_cast<float>(view.width) && c.y < static_cast<float>(view.height);
  };
  maxFixedWidthPt_ = 0.0f;
  const float pxPerPt = static_cast<float>(kMmPerPt * view.pxPerMm);
  for (const GlSegment& g : segments)
    if (g.normalKind.w == kFixedWidth && pxPerPt > 0.0f)
      maxFixedWidthPt_ = std::max(maxFixedWidthPt_, 2.0f * g.depth.z / pxPerPt);
  // In place: the ink is a maximum over segments, so their order does not matter.
  pointCount_ = static_cast<size_t>(std::partition(segments.begin(), segments.end(), asPoint) -
                                    segments.begin());
  uploadSize_ = {view.width, view.height};
  const size_t bytes = segments.size() * sizeof(GlSegment);
  if (bytes > capacity_) {
    glNamedBufferData(vbo_, static_cast<GLsizeiptr>(bytes), segments.data(), GL_DYNAMIC_DRAW);
    capacity_ = bytes;
  } else if (bytes > 0) {
    glNamedBufferSubData(vbo_, 0, static_cast<GLsizeiptr>(bytes), segments.data());
  }
  count_ = segments.size();
}

void GlStrokes::SetMask(const gl::Framebuffer& mask) {
  if (!farthest_ || farthest_->width() != mask.width() || farthest_->height() != mask.height())
    farthest_ = std::make_unique<gl::Framebuffer>(mask.width(), mask.height(),
                                                  gl::FramebufferOptions{0, true, false});
  farthest_->Bind();
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_ALWAYS);
  glDepthMask(GL_TRUE);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  farthestProgram_.Use();
  glBindTextureUnit(0, mask.depthTexture());
  glBindVertexArray(vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthFunc(GL_LESS);
  glDisable(GL_DEPTH_TEST);
}

void GlStrokes::Draw(const InkView& view, bool depthTest, int supersample, double depthTolerance,
                     double nearM, bool clear, GlStrokeStats* stats, const GlStyle& style) const {
  gl::GpuTimer timer;
  timer.Begin();
  glViewport(0, 0, view.width, view.height);
  if (clear) {
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
  }
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendEquation(GL_MAX);
  program_.Use();
  glUniform2f(program_.Uniform("outputSize"), static_cast<float>(view.width),
              static_cast<float>(view.height));
  glUniform1f(program_.Uniform("supersample"), static_cast<float>(supersample));
  glUniform1f(program_.Uniform("keep"), static_cast<float>(1.0 - depthTolerance));
  glUniform1f(program_.Uniform("nearM"), static_cast<float>(nearM));
  depthTest = depthTest && farthest_;
  glUniform1i(program_.Uniform("depthTest"), depthTest);
  if (depthTest) glBindTextureUnit(0, farthest_->depthTexture());
  const StyleParams& st = style.style;
  const glm::vec3 light(LightVector(st.lightAzimuthDeg, st.lightAltitudeDeg));
  glUniform3fv(program_.Uniform("light"), 1, &light.x);
  glUniform4f(program_.Uniform("styleWidths"), static_cast<float>(st.maxWidthPt),
              static_cast<float>(st.slopeWeight), static_cast<float>(st.minWidthPt),
              static_cast<float>(st.silhouetteWidthPt));
  glUniform1f(program_.Uniform("pxPerPt"), static_cast<float>(kMmPerPt * view.pxPerMm));
  glUniform1f(program_.Uniform("minDrawnPt"), static_cast<float>(style.minWidthPt));
  glBindVertexArray(vao_);
  // The widest stroke this style draws (W <= MW by equations 2-4), as a point's side.
  const double widestPt = std::max({st.maxWidthPt, st.silhouetteWidthPt, style.minWidthPt,
                                    static_cast<double>(maxFixedWidthPt_)});
  const double side = kPointSpanPx + 2.0 * (0.5 * widestPt * kMmPerPt * view.pxPerMm + 0.5);
  const bool points = uploadSize_ == glm::ivec2(view.width, view.height) && side <= maxPointSize_;
  const size_t pointCount = points ? pointCount_ : 0;
  // Vertex pulling, not instancing: llvmpipe runs instances of a few vertices slowly.
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, vbo_);
  if (pointCount) {
    glEnable(GL_PROGRAM_POINT_SIZE);
    glUniform1i(program_.Uniform("points"), 1);
    glUniform1i(program_.Uniform("first"), 0);
    glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(pointCount));
    glDisable(GL_PROGRAM_POINT_SIZE);
  }
  if (count_ > pointCount) {
    glUniform1i(program_.Uniform("points"), 0);
    glUniform1i(program_.Uniform("first"), static_cast<GLint>(pointCount));
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(6 * (count_ - pointCount)));
  }
  glBindVertexArray(0);
  glBlendEquation(GL_FUNC_ADD);
  glDisable(GL_BLEND);
  timer.End();
  if (stats) {
    stats->segments = count_;
    stats->gpuSeconds = timer.Seconds();
  }
}

Image InkImageFromCoverage(const gl::Framebuffer& fb) {
  std::vector<uint8_t> rgba = fb.ReadPixelsRgba(0, 0, fb.width(), fb.height());
  Image img(fb.width(), fb.height(), 1, 255);
  for (size_t k = 0; k < img.pixels.size(); ++k)
    img.pixels[k] = static_cast<uint8_t>(255 - rgba[k * 4]);
  return img;
}

}  // namespace penrelief
