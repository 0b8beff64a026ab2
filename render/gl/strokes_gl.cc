#include "render/gl/strokes_gl.h"

#include <algorithm>
#include <cmath>
#include <future>
#include <thread>
#include <utility>

#include "GlLayerShader.h"
#include "RenderGlShader.h"
#include "core/timer.h"
#include "gl/gpu_timer.h"
#include "render/mesh/raster.h"

namespace penrelief::render_gl {

std::vector<GlSegment> GlSegmentsOf(const lines::StrokeSet& strokes, const terrain::Camera& camera,
                                    const InkView& view) {
  std::vector<GlSegment> out;
  out.reserve(strokes.world.size());
  const double pxPerPt = terrain::kMmPerPt * view.pxPerMm;
  auto toOutput = [&](glm::dvec2 px) {
    return view.offsetPx + camera.PageFromScreen(px) * view.pxPerMm;
  };
  for (const lines::StrokeSet::Stroke& s : strokes.strokes) {
    terrain::ScreenPoint pb = camera.Project(strokes.world[s.first]);
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i) {
      const terrain::ScreenPoint pa = pb;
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

std::vector<GlSegment> GlRestyleSegmentsOf(const lines::DrainageEdges& edges,
                                           const lines::StrokeSet& silhouettes,
                                           const terrain::Camera& camera, const InkView& view) {
  std::vector<GlSegment> out = GlSegmentsOf(silhouettes, camera, view);
  for (GlSegment& g : out) g.normalKind.w = kSilhouetteWidth;
  out.reserve(out.size() + edges.from.size());
  auto toOutput = [&](glm::dvec2 px) {
    return view.offsetPx + camera.PageFromScreen(px) * view.pxPerMm;
  };
  for (size_t i = 0; i < edges.from.size(); ++i) {
    const terrain::ScreenPoint pa = camera.Project(edges.from[i]), pb = camera.Project(edges.to[i]);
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
                          {GL_FRAGMENT_SHADER, gl::RenderGlShader("candidates.frag")}}),
      radiiProgram_("radii", {{GL_COMPUTE_SHADER, gl::RenderGlShader("radii.comp")}}) {
  static_assert(sizeof(GlSegment) == 64, "GlSegment must match strokes.vert's std430 layout");
  glCreateVertexArrays(1, &vao_);
  glCreateBuffers(1, &vbo_);
  glCreateBuffers(1, &radii_);
  glCreateBuffers(1, &candidates_);
  glCreateTextures(GL_TEXTURE_BUFFER, 1, &candidatesTexture_);
  glCreateTextures(GL_TEXTURE_BUFFER, 1, &segmentsTexture_);
  glCreateTextures(GL_TEXTURE_BUFFER, 1, &radiiTexture_);
  // Never empty: candidates.frag reads a radius for every key, empty ones too.
  glNamedBufferData(radii_, sizeof(float), nullptr, GL_DYNAMIC_DRAW);
  glTextureBuffer(radiiTexture_, GL_R32F, radii_);
  GLfloat range[2] = {1.0f, 1.0f};
  glGetFloatv(GL_POINT_SIZE_RANGE, range);
  maxPointSize_ = range[1];
}

GlStrokes::~GlStrokes() {
  CancelCandidates();
  glDeleteTextures(1, &radiiTexture_);
  glDeleteTextures(1, &segmentsTexture_);
  glDeleteTextures(1, &candidatesTexture_);
  glDeleteBuffers(1, &candidates_);
  glDeleteBuffers(1, &radii_);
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
  const float pxPerPt = static_cast<float>(terrain::kMmPerPt * view.pxPerMm);
  for (const GlSegment& g : segments)
    if (g.normalKind.w == kFixedWidth && pxPerPt > 0.0f)
      maxFixedWidthPt_ = std::max(maxFixedWidthPt_, 2.0f * g.depth.z / pxPerPt);
  // In place: the ink is a maximum over segments, so their order does not matter.
  pointCount_ = static_cast<size_t>(std::partition(segments.begin(), segments.end(), asPoint) -
                                    segments.begin());
  uploadSize_ = {view.width, view.height};
  candidatesSize_ = {0, 0};
  const size_t bytes = segments.size() * sizeof(GlSegment);
  if (bytes > capacity_) {
    glNamedBufferData(vbo_, static_cast<GLsizeiptr>(bytes), segments.data(), GL_DYNAMIC_DRAW);
    glNamedBufferData(radii_, static_cast<GLsizeiptr>(segments.size() * sizeof(float)), nullptr,
                      GL_DYNAMIC_DRAW);
    // Texel fetches, not storage buffer loads: llvmpipe gathers from these several times faster.
    glTextureBuffer(segmentsTexture_, GL_RGBA32F, vbo_);
    glTextureBuffer(radiiTexture_, GL_R32F, radii_);
    capacity_ = bytes;
  } else if (bytes > 0) {
    glNamedBufferSubData(vbo_, 0, static_cast<GLsizeiptr>(bytes), segments.data());
  }
  count_ = segments.size();
  CancelCandidates();
  segments_ = std::make_shared<const std::vector<GlSegment>>(std::move(segments));
}

void GlStrokes::SetMask(const gl::Framebuffer& mask) {
  candidatesSize_ = {0, 0};
  CancelCandidates();
  if (!farthest_ || farthest_->width() != mask.width() || farthest_->height() != mask.height()) {
    farthest_ = std::make_unique<gl::Framebuffer>(mask.width(), mask.height(),
                                                  gl::FramebufferOptions{0, true, false});
    farthestRows_ = std::make_unique<gl::Framebuffer>(mask.width(), mask.height(),
                                                      gl::FramebufferOptions{0, true, false});
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_ALWAYS);
  glDepthMask(GL_TRUE);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  farthestProgram_.Use();
  glBindVertexArray(vao_);
  // Along x into farthestRows_, then along y into farthest_: 6 reads a sample, not 9.
  const std::pair<const gl::Framebuffer*, const gl::Framebuffer*> passes[] = {
      {&mask, farthestRows_.get()}, {farthestRows_.get(), farthest_.get()}};
  for (int k = 0; k < 2; ++k) {
    passes[k].second->Bind();
    glUniform2i(farthestProgram_.Uniform("axis"), k == 0, k == 1);
    glBindTextureUnit(0, passes[k].first->depthTexture());
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  glBindVertexArray(0);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthFunc(GL_LESS);
  glDisable(GL_DEPTH_TEST);
}

void GlStrokes::Grade(const InkView& view, const GlStyle& style) const {
  const lines::StyleParams& st = style.style;
  const glm::vec3 light(mesh::LightVector(st.lightAzimuthDeg, st.lightAltitudeDeg));
  radiiProgram_.Use();
  glUniform1ui(radiiProgram_.Uniform("count"), static_cast<GLuint>(count_));
  glUniform3fv(radiiProgram_.Uniform("light"), 1, &light.x);
  glUniform4f(radiiProgram_.Uniform("styleWidths"), static_cast<float>(st.maxWidthPt),
              static_cast<float>(st.slopeWeight), static_cast<float>(st.minWidthPt),
              static_cast<float>(st.silhouetteWidthPt));
  glUniform1f(radiiProgram_.Uniform("pxPerPt"),
              static_cast<float>(terrain::kMmPerPt * view.pxPerMm));
  glUniform1f(radiiProgram_.Uniform("minDrawnPt"), static_cast<float>(style.minWidthPt));
  glBindTextureUnit(0, segmentsTexture_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, radii_);
  if (count_ > 0) glDispatchCompute(static_cast<GLuint>((count_ + 63) / 64), 1, 1);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
}

// The widest stroke a style draws (W <= MW by equations 2-4), points.
double GlStrokes::WidestPt(const GlStyle& style) const {
  const lines::StyleParams& st = style.style;
  return std::max({st.maxWidthPt, st.silhouetteWidthPt, style.minWidthPt,
                   static_cast<double>(maxFixedWidthPt_)});
}

void GlStrokes::DrawSegments(const InkView& view, double widestPt) const {
  glBindVertexArray(vao_);
  const double side =
      kPointSpanPx + 2.0 * (0.5 * widestPt * terrain::kMmPerPt * view.pxPerMm + 0.5);
  const bool points = uploadSize_ == glm::ivec2(view.width, view.height) && side <= maxPointSize_;
  const size_t pointCount = points ? pointCount_ : 0;
  // Vertex pulling, not instancing: llvmpipe runs instances of a few vertices slowly.
  glBindTextureUnit(1, segmentsTexture_);
  glBindTextureUnit(2, radiiTexture_);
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
  Grade(view, style);
  program_.Use();
  glUniform1f(program_.Uniform("supersample"), static_cast<float>(supersample));
  glUniform1f(program_.Uniform("keep"), static_cast<float>(1.0 - depthTolerance));
  glUniform1f(program_.Uniform("nearM"), static_cast<float>(nearM));
  depthTest = depthTest && farthest_;
  glUniform1i(program_.Uniform("depthTest"), depthTest);
  if (depthTest) glBindTextureUnit(0, farthest_->depthTexture());
  glUniform2f(program_.Uniform("outputSize"), static_cast<float>(view.width),
              static_cast<float>(view.height));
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

int ListThreads() {
  return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 4);
}

}  // namespace

std::vector<uint32_t> ListCandidates(const std::vector<GlSegment>& segments,
                                     const CandidateListParams& p, int threads,
                                     const std::atomic<bool>* cancel) {
  const int w = p.width, h = p.height;
  const bool depthTest = !p.farthest.empty();
  const float ss = static_cast<float>(p.supersample),
              keep = static_cast<float>(1.0 - p.depthTolerance), near = static_cast<float>(p.nearM);
  const float reach = p.radiusPx + 0.5f;
  std::vector<uint32_t> lists(
      static_cast<size_t>(w) * static_cast<size_t>(h) * GlStrokes::kCandidates, kEmptyCandidate);
  constexpr unsigned K = GlStrokes::kCandidates;
  // A key is the distance over the reach in its top 8 bits, then the segment:
  // unique, so each list (its K least) is the same whatever the order
  // segments come in, and bands of rows can be listed apart.
  auto listBand = [&](int bandY0, int bandY1) {
    for (size_t index = 0; index < segments.size(); ++index) {
      if (cancel && index % 4096 == 0 && cancel->load(std::memory_order_relaxed)) return;
      const GlSegment& g = segments[index];
      const glm::vec2 a(g.ends.x, g.ends.y), b(g.ends.z, g.ends.w), ab = b - a;
      const float len2 = glm::dot(ab, ab);
      const int y0 = std::max(bandY0, static_cast<int>(std::floor(std::min(a.y, b.y) - reach))),
                y1 = std::min(bandY1 - 1, static_cast<int>(std::ceil(std::max(a.y, b.y) + reach)));
      if (y0 > y1) continue;
      const int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x, b.x) - reach))),
                x1 = std::min(w - 1, static_cast<int>(std::ceil(std::max(a.x, b.x) + reach)));
      for (int iy = y0; iy <= y1; ++iy) {
        // GL rows run bottom to top, like candidates.frag's gl_FragCoord.
        uint32_t* row = &lists[static_cast<size_t>(h - 1 - iy) * static_cast<size_t>(w) * K];
        for (int ix = x0; ix <= x1; ++ix) {
          const glm::vec2 q(static_cast<float>(ix) + 0.5f, static_cast<float>(iy) + 0.5f);
          const float t = len2 > 0.0f ? std::clamp(glm::dot(q - a, ab) / len2, 0.0f, 1.0f) : 0.0f;
          const glm::vec2 off = q - a - ab * t;
          const float distance2 = glm::dot(off, off);
          if (!(distance2 < reach * reach)) continue;  // no ink at the widest radius
          const uint32_t key =
              (static_cast<uint32_t>(std::sqrt(distance2) / reach * 255.0f) << 24) |
              static_cast<uint32_t>(index);
          uint32_t* list = row + static_cast<size_t>(ix) * K;
          if (key >= list[K - 1]) continue;  // nearer ones fill the list
          if (depthTest) {
            const glm::vec2 sp =
                glm::mix(glm::vec2(g.image.x, g.image.y), glm::vec2(g.image.z, g.image.w), t) * ss;
            if (!(sp.x >= 0.0f && sp.y >= 0.0f && sp.x < static_cast<float>(p.maskWidth) &&
                  sp.y < static_cast<float>(p.maskHeight)))
              continue;
            const float far =
                p.farthest[static_cast<size_t>(sp.y) * static_cast<size_t>(p.maskWidth) +
                           static_cast<size_t>(sp.x)];
            if (!(glm::mix(g.depth.x, g.depth.y, t) * near >= far * keep)) continue;
          }
          unsigned k = K - 1;
          for (; k > 0 && list[k - 1] > key; --k) list[k] = list[k - 1];
          list[k] = key;
        }
      }
    }
  };
  threads = std::clamp(threads, 1, std::max(1, h));
  std::vector<std::thread> workers;
  for (int k = 1; k < threads; ++k)
    workers.emplace_back(listBand, h * k / threads, h * (k + 1) / threads);
  listBand(0, h / threads);
  for (std::thread& t : workers) t.join();
  return lists;
}

CandidateListParams GlStrokes::ListParams(const InkView& view, bool depthTest, int supersample,
                                          double depthTolerance, double nearM,
                                          const GlStyle& style) const {
  CandidateListParams p;
  p.width = view.width;
  p.height = view.height;
  p.supersample = supersample;
  p.depthTolerance = depthTolerance;
  p.nearM = nearM;
  p.radiusPx = static_cast<float>(0.5 * WidestPt(style) * terrain::kMmPerPt * view.pxPerMm);
  // Draw's test, on the CPU against the 3 x 3 farthest mask read back once.
  if (depthTest && farthest_) {
    p.farthest = farthest_->ReadDepth();
    p.maskWidth = farthest_->width();
    p.maskHeight = farthest_->height();
  }
  return p;
}

void GlStrokes::CancelCandidates() {
  if (!pending_) return;
  pending_->cancel->store(true);
  pending_->lists.wait();
  pending_.reset();
}

bool GlStrokes::StartCandidates(const InkView& view, bool depthTest, int supersample,
                                double depthTolerance, double nearM, const GlStyle& style) {
  CancelCandidates();
  if (!segments_ || segments_->size() >= kMaxListedSegments || view.width <= 0 || view.height <= 0)
    return false;
  CandidateListParams p = ListParams(view, depthTest, supersample, depthTolerance, nearM, style);
  auto cancel = std::make_shared<std::atomic<bool>>(false);
  const glm::ivec2 size(view.width, view.height);
  const float radius = p.radiusPx;
  // Every core: a new view (Upload, SetMask) cancels it before drawing.
  pending_ =
      Pending{std::async(std::launch::async,
                         [segments = segments_, params = std::move(p), cancel] {
                           return ListCandidates(*segments, params, ListThreads(), cancel.get());
                         }),
              cancel, size, radius};
  return true;
}

bool GlStrokes::BuildCandidates(const InkView& view, bool depthTest, int supersample,
                                double depthTolerance, double nearM, const GlStyle& style,
                                GlStrokeStats* stats) {
  static_assert(kCandidates == 8, "candidates.frag reads two texels of four keys");
  candidatesSize_ = {0, 0};
  if (!segments_ || segments_->size() >= kMaxListedSegments || view.width <= 0 ||
      view.height <= 0) {
    CancelCandidates();
    return false;
  }
  Timer timer;
  const double radius = 0.5 * WidestPt(style) * terrain::kMmPerPt * view.pxPerMm;
  std::vector<uint32_t> lists;
  if (pending_ && pending_->size == glm::ivec2(view.width, view.height) &&
      radius <= pending_->radiusPx * (1.0 + 1e-6)) {  // started for this view and style
    lists = pending_->lists.get();
    candidatesRadius_ = pending_->radiusPx;
    pending_.reset();
  } else {
    CancelCandidates();
    CandidateListParams p = ListParams(view, depthTest, supersample, depthTolerance, nearM, style);
    candidatesRadius_ = p.radiusPx;
    lists = ListCandidates(*segments_, p, ListThreads());
  }
  const size_t bytes = lists.size() * sizeof(uint32_t);
  if (bytes != candidatesBytes_) {
    glNamedBufferData(candidates_, static_cast<GLsizeiptr>(bytes), lists.data(), GL_DYNAMIC_DRAW);
    glTextureBuffer(candidatesTexture_, GL_RGBA32UI, candidates_);
    candidatesBytes_ = bytes;
  } else {
    glNamedBufferSubData(candidates_, 0, static_cast<GLsizeiptr>(bytes), lists.data());
  }
  candidatesSize_ = {view.width, view.height};
  if (stats) {
    stats->segments = count_;
    stats->gpuSeconds = timer.Lap();
  }
  return true;
}

bool GlStrokes::CandidatesFit(const InkView& view, const GlStyle& style) const {
  return candidatesSize_ == glm::ivec2(view.width, view.height) &&
         0.5 * WidestPt(style) * terrain::kMmPerPt * view.pxPerMm <=
             candidatesRadius_ * (1.0 + 1e-6);
}

void GlStrokes::DrawCandidates(const InkView& view, const GlStyle& style, GlStrokeStats* stats,
                               bool inkOnPaper) const {
  gl::GpuTimer timer;
  timer.Begin();
  glViewport(0, 0, view.width, view.height);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  Grade(view, style);
  candidatesProgram_.Use();
  glUniform2f(candidatesProgram_.Uniform("outputSize"), static_cast<float>(view.width),
              static_cast<float>(view.height));
  glUniform1f(candidatesProgram_.Uniform("buildRadius"), candidatesRadius_);
  glUniform1ui(candidatesProgram_.Uniform("lastSegment"),
               static_cast<GLuint>(count_ > 0 ? count_ - 1 : 0));
  glUniform1i(candidatesProgram_.Uniform("inkOnPaper"), inkOnPaper ? 1 : 0);
  glBindTextureUnit(0, candidatesTexture_);
  glBindTextureUnit(1, radiiTexture_);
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

}  // namespace penrelief::render_gl
