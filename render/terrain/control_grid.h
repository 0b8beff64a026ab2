// The control grid: elevations resampled from a DEM onto a regular lattice in a
// metric CRS. Its nodes become the control net of the B-spline surface.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/big_vector.h"

namespace penrelief::terrain {

struct ControlGrid {
  int nx = 0;              // nodes along x (east)
  int ny = 0;              // nodes along y (north)
  double spacing = 0.0;    // node spacing, metres
  glm::dvec2 origin{0.0};  // CRS coordinates of node (0, 0), the south-west corner
  BigVector<double> z;     // true elevation in metres (NaN for a void), index j * nx + i

  double& at(int i, int j) { return z[static_cast<size_t>(j) * nx + i]; }
  double at(int i, int j) const { return z[static_cast<size_t>(j) * nx + i]; }
  glm::dvec2 NodeXY(int i, int j) const { return origin + spacing * glm::dvec2(i, j); }
  bool Empty() const { return nx == 0 || ny == 0; }
};

// What void filling did, for stats and warnings.
struct VoidFillReport {
  size_t voidNodes = 0;  // nodes that had no data and were filled
  size_t totalNodes = 0;
};

// Fills NaN nodes by membrane (harmonic) interpolation: a pull-push pyramid
// gives a first guess that over-relaxed Gauss-Seidel sweeps of Laplace's
// equation then settle, with every node that has data held fixed. The result is the
// smoothest surface through the surrounding data, without new extrema.
// Precondition: at least one node has data.
VoidFillReport FillVoids(ControlGrid& grid);

// As FillVoids, but the NaN nodes marked in `outside` (per node, voids where
// the surface is cut away) are filled ring by ring outward from the data, each
// with the mean of its neighbours filled before it: finite, within the range
// of the data bordering its void, in one pass. The membrane fills the rest.
VoidFillReport FillVoids(ControlGrid& grid, const std::vector<uint8_t>& outside);

}  // namespace penrelief::terrain
