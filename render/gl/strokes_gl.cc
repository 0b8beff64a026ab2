#include "render/gl/strokes_gl.h"

#include <algorithm>
#include <cmath>

#include "GlLayerShader.h"
#include "RenderGlShader.h"
#include "core/timer.h"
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
                        {GL_FRAGMENT_SHADER, gl::RenderGlShader("farthest.frag")}}),
      candidatesProgram_("candidates",
                         {{GL_VERTEX_SHADER, gl::GlLayerShader("blit.vert")},
                          {GL_FRAGMENT_SHADER, gl::RenderGlShader("candidates.frag")}}) {
  static_assert(sizeof(GlSegment) == 64, "GlSegment must match strokes.vert's std430 layout");
  glCreateVertexArrays(1, &vao_);
  glCreateBuffers(1, &vbo_);
  glCreateBuffers(1, &candidates_);
  glCreateTextures(GL_TEXTURE_BUFFER, 1, &candidatesTexture_);
  GLfloat range[2] = {1.0f, 1.0f};
  glGetFloatv(GL_POINT_SIZE_RANGE, range);
  maxPointSize_ = range[1];
}

GlStrokes::~GlStrokes() {
  glDeleteTextures(1, &candidatesTexture_);
  glDeleteBuffers(1, &candidates_);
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
  fixedCount_ = 0;
  const float pxPerPt = static_cast<float>(kMmPerPt * view.pxPerMm);
  for (const GlSegment& g : segments)
    if (g.normalKind.w == kFixedWidth) {
      ++fixedCount_;
      if (pxPerPt > 0.0f) maxFixedWidthPt_ = std::max(maxFixedWidthPt_, 2.0f * g.depth.z / pxPerPt);
    }
  // In place: the ink is a maximum over segments, so their order does not matter.
  pointCount_ = static_cast<size_t>(std::partition(segments.begin(), segments.end(), asPoint) -
                                    segments.begin());
  uploadSize_ = {view.width, view.height};
  candidatesSize_ = {0, 0};
  const size_t bytes = segments.size() * sizeof(GlSegment);
  if (bytes > capacity_) {
    glNamedBufferData(vbo_, static_cast<GLsizeiptr>(bytes), segments.data(), GL_DYNAMIC_DRAW);
    capacity_ = bytes;
  } else if (bytes > 0) {
    glNamedBufferSubData(vbo_, 0, static_cast<GLsizeiptr>(bytes), segments.data());
  }
  count_ = segments.size();
  segments_ = std::move(segments);
}

void GlStrokes::SetMask(const gl::Framebuffer& mask) {
  candidatesSize_ = {0, 0};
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

void GlStrokes::SetStyleUniforms(const gl::Program& program, const InkView& view,
                                 const GlStyle& style) const {
  const StyleParams& st = style.style;
  const glm::vec3 light(LightVector(st.lightAzimuthDeg, st.lightAltitudeDeg));
  glUniform2f(program.Uniform("outputSize"), static_cast<float>(view.width),
              static_cast<float>(view.height));
  glUniform3fv(program.Uniform("light"), 1, &light.x);
  glUniform4f(program.Uniform("styleWidths"), static_cast<float>(st.maxWidthPt),
              static_cast<float>(st.slopeWeight), static_cast<float>(st.minWidthPt),
              static_cast<float>(st.silhouetteWidthPt));
  glUniform1f(program.Uniform("pxPerPt"), static_cast<float>(kMmPerPt * view.pxPerMm));
  glUniform1f(program.Uniform("minDrawnPt"), static_cast<float>(style.minWidthPt));
}

// The widest stroke a style draws (W <= MW by equations 2-4), points.
double GlStrokes::WidestPt(const GlStyle& style) const {
  const StyleParams& st = style.style;
  return std::max({st.maxWidthPt, st.silhouetteWidthPt, style.minWidthPt,
                   static_cast<double>(maxFixedWidthPt_)});
}

void GlStrokes::DrawSegments(const InkView& view, double widestPt) const {
  glBindVertexArray(vao_);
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
  glUniform1f(program_.Uniform("supersample"), static_cast<float>(supersample));
  glUniform1f(program_.Uniform("keep"), static_cast<float>(1.0 - depthTolerance));
  glUniform1f(program_.Uniform("nearM"), static_cast<float>(nearM));
  depthTest = depthTest && farthest_;
  glUniform1i(program_.Uniform("depthTest"), depthTest);
  if (depthTest) glBindTextureUnit(0, farthest_->depthTexture());
  glUniform1f(program_.Uniform("buildRadius"), 0.0f);
  SetStyleUniforms(program_, view, style);
  DrawSegments(view, WidestPt(style));
  glBlendEquation(GL_FUNC_ADD);
  glDisable(GL_BLEND);
  timer.End();
  if (stats) {
    stats->segments = count_;
    stats->gpuSeconds = timer.Seconds();
  }
}

namespace {

// How candidates.frag grades a segment's width: a silhouette (bit 23), or a
// form line's slope ratio (7 bits) and parent facet normal, octahedral in 2 x 8 bits.
uint32_t GradingBits(const GlSegment& g) {
  if (g.normalKind.w == kSilhouetteWidth) return 0x800000u;
  glm::vec3 n(g.normalKind);
  const float slopeRatio = std::acos(std::clamp(n.z, -1.0f, 1.0f)) / 1.57079632679f;
  n /= std::max(std::abs(n.x) + std::abs(n.y) + std::abs(n.z), 1e-20f);
  glm::vec2 o(n.x, n.y);
  if (n.z < 0.0f)
    o = (1.0f - glm::abs(glm::vec2(n.y, n.x))) *
        glm::vec2(n.x >= 0.0f ? 1.0f : -1.0f, n.y >= 0.0f ? 1.0f : -1.0f);
  const glm::uvec2 q(glm::round(glm::clamp(o * 0.5f + 0.5f, 0.0f, 1.0f) * 255.0f));
  const uint32_t sr =
      static_cast<uint32_t>(std::lround(std::clamp(slopeRatio, 0.0f, 1.0f) * 127.0f));
  return (sr << 16) | (q.x << 8) | q.y;
}

}  // namespace

bool GlStrokes::BuildCandidates(const InkView& view, bool depthTest, int supersample,
                                double depthTolerance, double nearM, const GlStyle& style,
                                GlStrokeStats* stats) {
  static_assert(kCandidates % 4 == 0, "candidates.frag reads four keys a texel");
  candidatesSize_ = {0, 0};
  if (fixedCount_ > 0 || view.width <= 0 || view.height <= 0) return false;
  Timer timer;
  // Draw's test, on the CPU against the 3 x 3 farthest mask read back once.
  depthTest = depthTest && farthest_;
  const std::vector<float> farthest = depthTest ? farthest_->ReadDepth() : std::vector<float>{};
  const int maskW = depthTest ? farthest_->width() : 0, maskH = depthTest ? farthest_->height() : 0;
  const float ss = static_cast<float>(supersample), keep = static_cast<float>(1.0 - depthTolerance),
              near = static_cast<float>(nearM);
  candidatesRadius_ = static_cast<float>(0.5 * WidestPt(style) * kMmPerPt * view.pxPerMm);
  const float reach = candidatesRadius_ + 0.5f;
  const int w = view.width, h = view.height;
  constexpr uint32_t kEmpty = 0xFFFFFFFFu;
  std::vector<uint32_t> lists(static_cast<size_t>(w) * static_cast<size_t>(h) * kCandidates,
                              kEmpty);
  for (const GlSegment& g : segments_) {
    const glm::vec2 a(g.ends.x, g.ends.y), b(g.ends.z, g.ends.w), ab = b - a;
    const float len2 = glm::dot(ab, ab);
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x, b.x) - reach))),
              x1 = std::min(w - 1, static_cast<int>(std::ceil(std::max(a.x, b.x) + reach))),
              y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y, b.y) - reach))),
              y1 = std::min(h - 1, static_cast<int>(std::ceil(std::max(a.y, b.y) + reach)));
    const uint32_t bits = GradingBits(g);
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        const glm::vec2 q(static_cast<float>(ix) + 0.5f, static_cast<float>(iy) + 0.5f);
        const float t = len2 > 0.0f ? std::clamp(glm::dot(q - a, ab) / len2, 0.0f, 1.0f) : 0.0f;
        const glm::vec2 off = q - a - ab * t;
        const float distance2 = glm::dot(off, off);
        if (!(distance2 < reach * reach)) continue;  // no ink at the widest radius
        const float distance = std::sqrt(distance2);
        if (depthTest) {
          const glm::vec2 s =
              glm::mix(glm::vec2(g.image.x, g.image.y), glm::vec2(g.image.z, g.image.w), t) * ss;
          if (!(s.x >= 0.0f && s.y >= 0.0f && s.x < static_cast<float>(maskW) &&
                s.y < static_cast<float>(maskH)))
            continue;
          const float far = farthest[static_cast<size_t>(s.y) * static_cast<size_t>(maskW) +
                                     static_cast<size_t>(s.x)];
          if (!(glm::mix(g.depth.x, g.depth.y, t) * near >= far * keep)) continue;
        }
        // The key orders by distance (its top 8 bits, over the reach), then grading.
        const uint32_t key = (static_cast<uint32_t>(distance / reach * 255.0f) << 24) | bits;
        // GL rows run bottom to top, like candidates.frag's gl_FragCoord.
        uint32_t* list = &lists[(static_cast<size_t>(h - 1 - iy) * static_cast<size_t>(w) +
                                 static_cast<size_t>(ix)) *
                                kCandidates];
        if (key >= list[kCandidates - 1]) continue;
        unsigned k = kCandidates - 1;
        for (; k > 0 && list[k - 1] > key; --k) list[k] = list[k - 1];
        list[k] = key;
      }
    }
  }
  const size_t bytes = lists.size() * sizeof(uint32_t);
  if (bytes != candidatesBytes_) {
    glNamedBufferData(candidates_, static_cast<GLsizeiptr>(bytes), lists.data(), GL_DYNAMIC_DRAW);
    glTextureBuffer(candidatesTexture_, GL_RGBA32UI, candidates_);
    candidatesBytes_ = bytes;
  } else {
    glNamedBufferSubData(candidates_, 0, static_cast<GLsizeiptr>(bytes), lists.data());
  }
  candidatesSize_ = {w, h};
  if (stats) {
    stats->segments = count_;
    stats->gpuSeconds = timer.Lap();
  }
  return true;
}

bool GlStrokes::CandidatesFit(const InkView& view, const GlStyle& style) const {
  return candidatesSize_ == glm::ivec2(view.width, view.height) &&
         0.5 * WidestPt(style) * kMmPerPt * view.pxPerMm <= candidatesRadius_ * (1.0 + 1e-6);
}

void GlStrokes::DrawCandidates(const InkView& view, const GlStyle& style,
                               GlStrokeStats* stats) const {
  gl::GpuTimer timer;
  timer.Begin();
  glViewport(0, 0, view.width, view.height);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  candidatesProgram_.Use();
  SetStyleUniforms(candidatesProgram_, view, style);
  glUniform1f(candidatesProgram_.Uniform("buildRadius"), candidatesRadius_);
  glUniform1ui(candidatesProgram_.Uniform("candidateCount"), kCandidates);
  glUniform1f(candidatesProgram_.Uniform("reach"),
              static_cast<float>(0.5 * WidestPt(style) * kMmPerPt * view.pxPerMm + 0.5));
  glBindTextureUnit(0, candidatesTexture_);
  glBindVertexArray(vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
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
