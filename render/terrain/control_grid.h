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

// A uniform grid (xs and ys empty) or a graded one: rectilinear, column i at
// xs[i] and row j at ys[j], the spacing changing along each axis (see
// render/terrain/graded_grid.h).
struct ControlGrid {
  int nx = 0;                  // nodes along x (east)
  int ny = 0;                  // nodes along y (north)
  double spacing = 0.0;        // node spacing, metres; the finest one of a graded grid
  glm::dvec2 origin{0.0};      // CRS coordinates of node (0, 0), the south-west corner
  std::vector<double> xs, ys;  // a graded grid's columns and rows (CRS), increasing
  BigVector<double> z;         // true elevation in metres (NaN for a void), index j * nx + i

  double& at(int i, int j) { return z[static_cast<size_t>(j) * nx + i]; }
  double at(int i, int j) const { return z[static_cast<size_t>(j) * nx + i]; }
  bool Graded() const { return !xs.empty(); }
  double NodeX(int i) const { return xs.empty() ? origin.x + spacing * i : xs[i]; }
  double NodeY(int j) const { return ys.empty() ? origin.y + spacing * j : ys[j]; }
  glm::dvec2 NodeXY(int i, int j) const { return {NodeX(i), NodeY(j)}; }
  // The node indices of a CRS point, fractional and linear between nodes
  // (extended past the ends with the end spacing).
  glm::dvec2 IndexAt(glm::dvec2 crs) const;
  // The nearest node to a CRS point, clamped to the grid.
  glm::ivec2 NearestNode(glm::dvec2 crs) const;
  // The ground area a node stands for: half-way to its neighbours on each side.
  double CellArea(int i, int j) const;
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
