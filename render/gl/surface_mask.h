// The paper's surface mask on the GPU (Mower 2010, Figure 6: the z-buffer of
// the emissive surface): the B-spline patches tessellated by tessellation
// shaders that evaluate the same clamped cubic surface as BSplineSurface, with
// each patch's levels from PlanTessellation (Tessellate's density and error
// rule), drawn into a depth buffer at the mask's supersampling. RasterizeDepth
// is its CPU reference.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include <epoxy/gl.h>
#include <glm/glm.hpp>

#include "gl/framebuffer.h"
#include "gl/program.h"
#include "render/mesh/raster.h"
#include "render/mesh/tessellate.h"
#include "render/terrain/bspline.h"
#include "render/terrain/camera.h"

namespace penrelief::render_gl {

// One GL patch: a rectangle of knot-span patch (pu, pv) with its levels.
struct GlPatch {
  glm::ivec2 patch{0};
  glm::vec4 rect{0, 1, 0, 1};  // (u0, u1, v0, v1) within the span
  glm::vec4 outer{1};          // edges u = u0, v = v0, u = u1, v = v1
  glm::vec2 inner{1};          // along u, along v
};

// Splits every planned patch into rectangles whose levels stay within
// maxLevel (GL_MAX_TESS_GEN_LEVEL): a whole column of patches splits along u
// into as many pieces as its finest u-edge needs, a whole row along v, so the
// pieces of neighbouring patches meet at the same points (watertight).
std::vector<GlPatch> GlPatchesFromPlan(const mesh::TessellationPlan& plan, int maxLevel);

// clip = clipFromWorld (world, 1): x and y over the image sampled at
// ((i + 0.5) / supersample) pixels like RasterizeDepth, w the depth along the
// view axis and z the near distance (so depth clipping is the near plane's).
glm::dmat4 MaskClipFromWorld(const terrain::Camera& camera);

// The bound framebuffer cleared for a depth-only mask pass: reversed depth
// (cleared to 0, GL_GREATER, [0, 1] clip z), no culling, no colour writes.
void BeginMaskDepthPass();

struct GlMaskStats {
  size_t glPatches = 0;
  double gpuSeconds = 0.0;   // the tessellated draw, from a timer query
  double readSeconds = 0.0;  // reading the depth back (wall clock)
};

// The control net on the GPU and the programs that draw it. Needs a current
// OpenGL 4.5 context for its whole life.
class GlSurface {
 public:
  explicit GlSurface(const terrain::BSplineSurface& surface);
  ~GlSurface();
  GlSurface(const GlSurface&) = delete;
  GlSurface& operator=(const GlSurface&) = delete;

  // Draws the surface's depth into `target` (bound here; its size is the
  // camera's times the supersampling) with GL_GREATER on a buffer cleared to 0.
  void DrawDepth(const std::vector<GlPatch>& patches, const terrain::Camera& camera,
                 const gl::Framebuffer& target, GlMaskStats* stats = nullptr) const;
  int maxLevel() const { return maxLevel_; }

 private:
  int nx_, ny_, maxLevel_ = 64;
  GLuint zTex_ = 0, xTex_ = 0, yTex_ = 0, vao_ = 0;
  mutable GLuint vbo_ = 0;
  mutable size_t vboBytes_ = 0;
  gl::Program program_;
};

// The mask's depth buffer as a DepthRaster (1 / depth, 0 for sky), read back once.
mesh::DepthRaster ReadDepthRaster(const gl::Framebuffer& target, const terrain::Camera& camera,
                                  int supersample);

// Plans, draws and reads back the mask: the GPU counterpart of
// RasterizeDepth(Tessellate(surface, camera, params), camera, supersample).
mesh::DepthRaster RasterizeDepthGl(const terrain::BSplineSurface& surface,
                                   const terrain::Camera& camera,
                                   const mesh::TessellationParams& params, int supersample,
                                   GlMaskStats* stats = nullptr);

}  // namespace penrelief::render_gl
