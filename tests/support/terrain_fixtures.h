// Analytic terrain for the line tests: Gaussian hills, and whether the
// surface hides a point from the camera, by marching the ray.
#pragma once

#include <glm/glm.hpp>

#include "render/terrain/bspline.h"
#include "render/terrain/camera.h"

namespace penrelief::test {

// A Gaussian hill of height `h` and standard deviation `sigma` centred on (cx, cy).
double Gauss(double x, double y, double cx, double cy, double h, double sigma);

// Whether the surface hides `p`: the ray from the eye, raised `raisePx`
// pixels at p's distance (the mask passes points within one of its samples
// of an outline), runs 0.5 m below the surface somewhere from 5 m out to
// `marginM` short of p, sampled every `stepM`.
bool HiddenByTerrain(const terrain::BSplineSurface& s, const terrain::Camera& cam,
                     const glm::dvec3& p, double raisePx, double marginM, double stepM);

}  // namespace penrelief::test
