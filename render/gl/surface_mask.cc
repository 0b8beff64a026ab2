#include "render/gl/surface_mask.h"

#include <algorithm>
#include <cmath>

#include "RenderGlShader.h"
#include "core/error.h"
#include "core/timer.h"
#include "gl/gpu_timer.h"

namespace penrelief::render_gl {
namespace {

// Tessellated vertices (estimated) per draw; see GlSurface::DrawDepth.
constexpr size_t kDrawVertexBudget = 32768;

int CeilDiv(int a, int b) {
  return (a + b - 1) / b;
}

GLuint MakeFloatTexture(GLenum target, int w, int h, const std::vector<float>& data) {
  GLuint t = 0;
  glCreateTextures(target, 1, &t);
  if (target == GL_TEXTURE_1D) {
    glTextureStorage1D(t, 1, GL_R32F, w);
    glTextureSubImage1D(t, 0, 0, w, GL_RED, GL_FLOAT, data.data());
  } else {
    glTextureStorage2D(t, 1, GL_R32F, w, h);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTextureSubImage2D(t, 0, 0, 0, w, h, GL_RED, GL_FLOAT, data.data());
  }
  glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return t;
}

}  // namespace

std::vector<GlPatch> GlPatchesFromPlan(const mesh::TessellationPlan& plan, int maxLevel) {
  const int PU = plan.patchesU, PV = plan.patchesV;
  std::vector<int> su(static_cast<size_t>(PU), 1), sv(static_cast<size_t>(PV), 1);
  for (int b = 0; b <= PV; ++b)
    for (int a = 0; a < PU; ++a)
      su[a] = std::max(su[a], CeilDiv(plan.uEdgeCount[plan.UEdge(a, b)], maxLevel));
  for (int b = 0; b < PV; ++b)
    for (int a = 0; a <= PU; ++a) {
      int n = CeilDiv(plan.vEdgeCount[plan.VEdge(a, b)], maxLevel);
      sv[b] = std::max(sv[b], n);
    }
  std::vector<GlPatch> out;
  for (int pv = 0; pv < PV; ++pv)
    for (int pu = 0; pu < PU; ++pu) {
      const mesh::PatchSubdivision& p = plan.patches[static_cast<size_t>(pv) * PU + pu];
      if (p.nu == 0) continue;
      const int nu = su[pu], nv = sv[pv];
      auto level = [](int count, int pieces) {
        return static_cast<float>(std::max(1, CeilDiv(count, pieces)));
      };
      for (int iv = 0; iv < nv; ++iv)
        for (int iu = 0; iu < nu; ++iu) {
          GlPatch g;
          g.patch = {pu, pv};
          g.rect = {static_cast<float>(iu) / nu, static_cast<float>(iu + 1) / nu,
                    static_cast<float>(iv) / nv, static_cast<float>(iv + 1) / nv};
          g.outer[0] = level(iu == 0 ? plan.vEdgeCount[plan.VEdge(pu, pv)] : p.nv, nv);
          g.outer[1] = level(iv == 0 ? plan.uEdgeCount[plan.UEdge(pu, pv)] : p.nu, nu);
          g.outer[2] = level(iu == nu - 1 ? plan.vEdgeCount[plan.VEdge(pu + 1, pv)] : p.nv, nv);
          g.outer[3] = level(iv == nv - 1 ? plan.uEdgeCount[plan.UEdge(pu, pv + 1)] : p.nu, nu);
          g.inner = {level(p.nu, nu), level(p.nv, nv)};
          out.push_back(g);
        }
    }
  return out;
}

void BeginMaskDepthPass() {
  glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glClearDepth(0.0);
  glClear(GL_DEPTH_BUFFER_BIT | GL_COLOR_BUFFER_BIT);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
}

glm::dmat4 MaskClipFromWorld(const terrain::Camera& camera) {
  const glm::dvec3 f = camera.forward(), r = camera.right(), u = camera.up(), e = camera.eye();
  const glm::dvec2 c = camera.Project(e + f).px;  // the principal point
  const double fp = camera.focalPx(), w = camera.width(), h = camera.height();
  // Rows over d = p - eye: NDC x = 2 px / W - 1, NDC y = 1 - 2 py / H, times depth.
  const glm::dvec3 rx = (2.0 / w) * (c.x * f + fp * r) - f;
  const glm::dvec3 ry = f - (2.0 / h) * (c.y * f - fp * u);
  glm::dmat4 m(0.0);  // column-major: m[col][row]
  const glm::dvec3 rows[3] = {rx, ry, f};
  const int rowIndex[3] = {0, 1, 3};
  for (int k = 0; k < 3; ++k) {
    for (int col = 0; col < 3; ++col) m[col][rowIndex[k]] = rows[k][col];
    m[3][rowIndex[k]] = -glm::dot(rows[k], e);
  }
  m[3][2] = camera.nearM();
  return m;
}

GlSurface::GlSurface(const terrain::BSplineSurface& surface)
    : nx_(surface.net().nx()), ny_(surface.net().ny()) {
  const terrain::ControlNet& net = surface.net();
  GLint maxSize = 0, maxLevel = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
  glGetIntegerv(GL_MAX_TESS_GEN_LEVEL, &maxLevel);
  maxLevel_ = std::max(1, static_cast<int>(maxLevel));
  if (nx_ > maxSize || ny_ > maxSize)
    ThrowData("OpenGL: the " + std::to_string(nx_) + " x " + std::to_string(ny_) +
              " control net exceeds the driver's texture limit of " + std::to_string(maxSize) +
              "; use --backend cpu");
  std::vector<float> z(net.z.begin(), net.z.end());
  std::vector<float> xs(net.xs.begin(), net.xs.end()), ys(net.ys.begin(), net.ys.end());
  zTex_ = MakeFloatTexture(GL_TEXTURE_2D, nx_, ny_, z);
  xTex_ = MakeFloatTexture(GL_TEXTURE_1D, nx_, 1, xs);
  yTex_ = MakeFloatTexture(GL_TEXTURE_1D, ny_, 1, ys);
  program_ =
      gl::Program("surface mask", {{GL_VERTEX_SHADER, gl::RenderGlShader("surface.vert")},
                                   {GL_TESS_CONTROL_SHADER, gl::RenderGlShader("surface.tesc")},
                                   {GL_TESS_EVALUATION_SHADER, gl::RenderGlShader("surface.tese")},
                                   {GL_FRAGMENT_SHADER, gl::RenderGlShader("surface_depth.frag")}});
  glCreateVertexArrays(1, &vao_);
  glCreateBuffers(1, &vbo_);
  glVertexArrayVertexBuffer(vao_, 0, vbo_, 0, sizeof(GlPatch));
  glEnableVertexArrayAttrib(vao_, 0);
  glVertexArrayAttribIFormat(vao_, 0, 2, GL_INT, offsetof(GlPatch, patch));
  glVertexArrayAttribBinding(vao_, 0, 0);
  const GLuint floats[3] = {1, 2, 3};
  const GLint sizes[3] = {4, 4, 2};
  const GLuint offsets[3] = {offsetof(GlPatch, rect), offsetof(GlPatch, outer),
                             offsetof(GlPatch, inner)};
  for (int k = 0; k < 3; ++k) {
    glEnableVertexArrayAttrib(vao_, floats[k]);
    glVertexArrayAttribFormat(vao_, floats[k], sizes[k], GL_FLOAT, GL_FALSE, offsets[k]);
    glVertexArrayAttribBinding(vao_, floats[k], 0);
  }
}

GlSurface::~GlSurface() {
  GLuint tex[] = {zTex_, xTex_, yTex_};
  glDeleteTextures(3, tex);
  glDeleteBuffers(1, &vbo_);
  glDeleteVertexArrays(1, &vao_);
}

void GlSurface::DrawDepth(const std::vector<GlPatch>& patches, const terrain::Camera& camera,
                          const gl::Framebuffer& target, GlMaskStats* stats) const {
  const size_t bytes = patches.size() * sizeof(GlPatch);
  if (bytes > vboBytes_) {
    glNamedBufferData(vbo_, static_cast<GLsizeiptr>(bytes), patches.data(), GL_DYNAMIC_DRAW);
    vboBytes_ = bytes;
  } else if (bytes > 0) {
    glNamedBufferSubData(vbo_, 0, static_cast<GLsizeiptr>(bytes), patches.data());
  }
  target.Bind();
  gl::GpuTimer timer;
  timer.Begin();
  BeginMaskDepthPass();
  program_.Use();
  glm::mat4 m(MaskClipFromWorld(camera));
  glUniformMatrix4fv(program_.Uniform("clipFromWorld"), 1, GL_FALSE, &m[0][0]);
  glUniform2i(program_.Uniform("netSize"), nx_, ny_);
  glBindTextureUnit(0, zTex_);
  glBindTextureUnit(1, xTex_);
  glBindTextureUnit(2, yTex_);
  glBindVertexArray(vao_);
  glPatchParameteri(GL_PATCH_VERTICES, 1);
  // llvmpipe (Mesa 22.3) drops patches when one draw tessellates into too
  // many vertices (on Figure 13: about 1.0e5 of the estimate below are drawn
  // whole, 1.5e5 are not), so draws stay well under that.
  const size_t budget = kDrawVertexBudget;
  size_t first = 0, vertices = 0;
  for (size_t k = 0; k <= patches.size(); ++k) {
    size_t v = 0;
    if (k < patches.size()) {
      const GlPatch& g = patches[k];
      v = static_cast<size_t>((g.inner.x + 1) * (g.inner.y + 1) + g.outer[0] + g.outer[1] +
                              g.outer[2] + g.outer[3]);
    }
    if (k == patches.size() || (vertices + v > budget && k > first)) {
      if (k > first)
        glDrawArrays(GL_PATCHES, static_cast<GLint>(first), static_cast<GLsizei>(k - first));
      first = k;
      vertices = 0;
    }
    vertices += v;
  }
  glBindVertexArray(0);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glClipControl(GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
  glDepthFunc(GL_LESS);
  glDisable(GL_DEPTH_TEST);
  timer.End();
  if (stats) {
    stats->glPatches = patches.size();
    stats->gpuSeconds = timer.Seconds();
  }
}

mesh::DepthRaster ReadDepthRaster(const gl::Framebuffer& target, const terrain::Camera& camera,
                                  int supersample) {
  mesh::DepthRaster r;
  r.supersample = supersample;
  r.width = target.width();
  r.height = target.height();
  std::vector<float> d = target.ReadDepth();
  const float scale = static_cast<float>(1.0 / camera.nearM());
  r.invDepth.assign(d.size(), 0.0f);
  for (size_t i = 0; i < d.size(); ++i) r.invDepth[i] = d[i] * scale;
  return r;
}

mesh::DepthRaster RasterizeDepthGl(const terrain::BSplineSurface& surface,
                                   const terrain::Camera& camera,
                                   const mesh::TessellationParams& params, int supersample,
                                   GlMaskStats* stats) {
  GlSurface gpu(surface);
  std::vector<GlPatch> patches =
      GlPatchesFromPlan(mesh::PlanTessellation(surface, camera, params), gpu.maxLevel());
  gl::Framebuffer target(camera.width() * supersample, camera.height() * supersample,
                         {.samples = 0, .depth = true, .color = false});
  gpu.DrawDepth(patches, camera, target, stats);
  Timer timer;
  mesh::DepthRaster r = ReadDepthRaster(target, camera, supersample);
  if (stats) stats->readSeconds = timer.Lap();
  return r;
}

}  // namespace penrelief::render_gl
