// Uniform cubic, non-rational B-spline surface over the control grid, with
// clamped knots so it passes through the corner nodes and its edges follow the
// edge rows (Mower 2010, "Building a B-Spline Surface from Elevation Data";
// basis and derivatives after Piegl and Tiller, The NURBS Book, A2.2-A2.3).
//
// The control net is rectilinear: control point (i, j) is (xs[i], ys[j], z[i, j]).
// So x depends on u alone and y on v alone, which makes the surface a height
// field (x and y are strictly increasing) and lets evaluation over (u, v) grids
// separate: z is the only true tensor product.
#pragma once

#include <array>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "render/terrain/control_grid.h"

namespace penrelief::terrain {

// Control points relative to a local origin, z already exaggerated.
struct ControlNet {
  std::vector<double> xs;  // nx values, strictly increasing (east)
  std::vector<double> ys;  // ny values, strictly increasing (north)
  std::vector<double> z;   // nx * ny values, index j * nx + i
  int nx() const { return static_cast<int>(xs.size()); }
  int ny() const { return static_cast<int>(ys.size()); }
};

// Builds the control net of a (void-free) grid: positions relative to
// `originXY` (CRS metres), heights times `verticalExaggeration`.
ControlNet NetFromGrid(const ControlGrid& grid, glm::dvec2 originXY, double verticalExaggeration);

// A surface point with its first partial derivatives and unit upward normal.
struct SurfacePoint {
  glm::dvec3 p{0.0};
  glm::dvec3 du{0.0};
  glm::dvec3 dv{0.0};
  glm::dvec3 normal{0.0, 0.0, 1.0};
};

// Second partial derivatives, for error bounds and continuity tests.
struct SurfaceSecond {
  glm::dvec3 duu{0.0};
  glm::dvec3 duv{0.0};
  glm::dvec3 dvv{0.0};
};

// The four non-zero cubic basis functions on one knot span, and derivatives.
struct SpanBasis {
  int span = 0;  // first control point index of the span
  std::array<double, 4> n{};
  std::array<double, 4> d1{};
  std::array<double, 4> d2{};
};

// Clamped uniform cubic basis for `count` control points at parameter t in
// [0, count - 3]; t outside is clamped. Precondition: count >= 4.
SpanBasis CubicBasis(int count, double t);

class BSplineSurface {
 public:
  // Precondition: net.nx() >= 4 and net.ny() >= 4.
  explicit BSplineSurface(ControlNet net);

  const ControlNet& net() const { return net_; }
  // Parameter ranges: u in [0, uMax()], v in [0, vMax()]; one unit per knot span.
  double uMax() const { return net_.nx() - 3; }
  double vMax() const { return net_.ny() - 3; }
  int patchesU() const { return net_.nx() - 3; }
  int patchesV() const { return net_.ny() - 3; }

  glm::dvec3 Position(double u, double v) const;
  SurfacePoint Evaluate(double u, double v) const;
  SurfaceSecond EvaluateSecond(double u, double v) const;

  // Evaluates the points of the grid us x vs into out[j * us.size() + i],
  // reusing each column's and row's basis (the tensor product separates).
  void EvaluateGrid(std::span<const double> us, std::span<const double> vs,
                    std::span<SurfacePoint> out) const;

  // The 16 control points that bound patch (pu, pv) (convex hull property).
  std::array<glm::dvec3, 16> PatchHull(int pu, int pv) const;

  // The point for bases from CubicBasis(net().nx(), u) and CubicBasis(net().ny(), v):
  // Evaluate(u, v) bit for bit, for callers that reuse one basis many times.
  SurfacePoint Combine(const SpanBasis& bu, const SpanBasis& bv) const;

 private:
  ControlNet net_;
};

// Unit upward normal from the partials of a height-field surface.
inline glm::dvec3 NormalFromPartials(const glm::dvec3& du, const glm::dvec3& dv) {
  glm::dvec3 n = glm::cross(du, dv);
  double len = glm::length(n);
  return len > 0.0 ? n / len : glm::dvec3(0.0, 0.0, 1.0);
}

}  // namespace penrelief::terrain
