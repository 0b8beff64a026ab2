#include "render/gl/mesh_depth.h"

#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "RenderGlShader.h"
#include "gl/gpu_timer.h"
#include "render/gl/surface_mask.h"

namespace penrelief::render_gl {
namespace {

void Fill(GLuint buffer, size_t& capacity, const void* data, size_t bytes) {
  if (bytes > capacity) {
    glNamedBufferData(buffer, static_cast<GLsizeiptr>(bytes), data, GL_DYNAMIC_DRAW);
    capacity = bytes;
  } else if (bytes > 0) {
    glNamedBufferSubData(buffer, 0, static_cast<GLsizeiptr>(bytes), data);
  }
}

}  // namespace

GlMeshDepth::GlMeshDepth()
    : program_("mesh depth", {{GL_VERTEX_SHADER, gl::RenderGlShader("mesh_depth.vert")},
                              {GL_FRAGMENT_SHADER, gl::RenderGlShader("surface_depth.frag")}}) {
  glCreateVertexArrays(1, &vao_);
  glCreateBuffers(1, &vbo_);
  glCreateBuffers(1, &ibo_);
  glVertexArrayVertexBuffer(vao_, 0, vbo_, 0, sizeof(glm::vec3));
  glVertexArrayElementBuffer(vao_, ibo_);
  glEnableVertexArrayAttrib(vao_, 0);
  glVertexArrayAttribFormat(vao_, 0, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(vao_, 0, 0);
}

GlMeshDepth::~GlMeshDepth() {
  glDeleteBuffers(1, &vbo_);
  glDeleteBuffers(1, &ibo_);
  glDeleteVertexArrays(1, &vao_);
}

double GlMeshDepth::Draw(const mesh::SurfaceMesh& mesh, const terrain::Camera& camera,
                         const gl::Framebuffer& target) {
  // Positions relative to the eye, so single precision keeps millimetres far out.
  const glm::dvec3 eye = camera.eye();
  std::vector<glm::vec3> positions(mesh.positions.size());
  for (size_t i = 0; i < positions.size(); ++i) positions[i] = glm::vec3(mesh.positions[i] - eye);
  Fill(vbo_, vboBytes_, positions.data(), positions.size() * sizeof(glm::vec3));
  Fill(ibo_, iboBytes_, mesh.triangles.data(), mesh.triangles.size() * sizeof(mesh.triangles[0]));
  target.Bind();
  gl::GpuTimer timer;
  timer.Begin();
  BeginMaskDepthPass();
  program_.Use();
  const glm::mat4 m(MaskClipFromWorld(camera) * glm::translate(glm::dmat4(1.0), eye));
  glUniformMatrix4fv(program_.Uniform("clipFromEye"), 1, GL_FALSE, &m[0][0]);
  glBindVertexArray(vao_);
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * mesh.triangles.size()), GL_UNSIGNED_INT,
                 nullptr);
  glBindVertexArray(0);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glClipControl(GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
  glDepthFunc(GL_LESS);
  glDisable(GL_DEPTH_TEST);
  timer.End();
  return timer.Seconds();
}

}  // namespace penrelief::render_gl
