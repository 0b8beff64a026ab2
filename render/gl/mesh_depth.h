// A tessellated mesh's own depth on the GPU: its triangles drawn into the
// mask's depth buffer (near / depth, GL_GREATER) with MaskClipFromWorld, so
// it samples like RasterizeDepth(mesh), its CPU reference. The preview's
// coarse frames draw their mask this way: the mesh is already on the CPU, and
// llvmpipe sets up its triangles faster than it runs the tessellation shaders.
#pragma once

#include <epoxy/gl.h>

#include "gl/framebuffer.h"
#include "gl/program.h"
#include "render/mesh/surface_mesh.h"
#include "render/terrain/camera.h"

namespace penrelief::render_gl {

// Needs a current OpenGL 4.5 context for its whole life.
class GlMeshDepth {
 public:
  GlMeshDepth();
  ~GlMeshDepth();
  GlMeshDepth(const GlMeshDepth&) = delete;
  GlMeshDepth& operator=(const GlMeshDepth&) = delete;

  // Draws the mesh's depth into `target` (bound here; the camera's size times
  // the supersampling) on a buffer cleared to 0. Returns the GPU's seconds.
  double Draw(const mesh::SurfaceMesh& mesh, const terrain::Camera& camera,
              const gl::Framebuffer& target);

 private:
  gl::Program program_;
  GLuint vao_ = 0, vbo_ = 0, ibo_ = 0;
  size_t vboBytes_ = 0, iboBytes_ = 0;
};

}  // namespace penrelief::render_gl
