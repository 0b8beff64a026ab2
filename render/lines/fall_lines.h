// Fall lines on the exact B-spline height field: streamlines of the downhill
// gradient, integrated in ground coordinates with an adaptive Runge-Kutta
// 3(2) pair (Bogacki and Shampine 1989, "A 3(2) pair of Runge-Kutta
// formulas"). These are the lines Imhof (Cartographic Relief Presentation,
// 1965/1982, ch. 9) and Davis draw hachures along.
//
// The surface is (x(u), y(v), z(u, v)), so the ground gradient is
// (z_u / x_u, z_v / y_v) and a unit ground step ds moves the parameters by
// (dx / x_u, dy / y_v): the state is (u, v), the independent variable is
// ground arc length in metres, and the error is measured in ground metres.
#pragma once

#include <optional>

#include <glm/glm.hpp>

#include "render/terrain/bspline.h"

namespace penrelief::lines {

// The fall field at one parameter point.
struct FallSample {
  glm::dvec3 p{0.0};         // surface point, world frame
  glm::dvec3 normal{0.0};    // unit upward normal
  glm::dvec2 gradient{0.0};  // (dz/dx, dz/dy) on the ground
  double slope = 0.0;        // |gradient|, rise over run
};

FallSample SampleFall(const terrain::BSplineSurface& s, glm::dvec2 uv);

// Surface parameters of the point above world (x, y), by safeguarded Newton
// on the monotone x(u) and y(v); nullopt outside the surface.
std::optional<glm::dvec2> FastParamsAtXY(const terrain::BSplineSurface& s, glm::dvec2 xy);

// The first surface point on the ray origin + t dir (t > 0) near a starting
// guess `guessT`, by Newton on (u, v, t); nullopt when it does not converge
// to within 1e-6 m or leaves the surface.
struct RayHit {
  glm::dvec2 uv{0.0};
  double t = 0.0;
};
std::optional<RayHit> RefineRayHit(const terrain::BSplineSurface& s, const glm::dvec3& origin,
                                   const glm::dvec3& dir, double guessT);

struct FallStepParams {
  double tolM = 0.01;   // local error per step, ground metres
  double maxStepM = 1;  // longest step, ground metres
  double minStepM = 1e-6;
  double minSlope = 1e-4;  // rise over run below which the field stops (a flat)
};

// One accepted step of the downhill (sign = +1) or uphill (sign = -1) fall
// line from `uv` with a trial step `h` (updated to the next trial). Returns
// nullopt at a flat, at the surface's edge, or when the step would have to
// be smaller than minStepM.
std::optional<glm::dvec2> FallStep(const terrain::BSplineSurface& s, glm::dvec2 uv, int sign,
                                   double& h, const FallStepParams& params);

}  // namespace penrelief::lines
