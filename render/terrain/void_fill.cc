// Void filling by membrane interpolation (discrete Laplace equation with the
// known nodes as Dirichlet data and natural boundaries at the grid edge),
// solved coarse to fine: a pull-push pyramid supplies the first guess at each
// level and successive over-relaxation settles it. Voids outside the surface
// get a cheap outward extension instead (FillVoids with `outside`).
#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "render/terrain/control_grid.h"

namespace penrelief::terrain {
namespace {

constexpr int kMaxSweepsPerLevel = 400;
// Sweeps stop once no node moves by more than this in a sweep: the fill then
// lies within about 0.15 m of the exact membrane on a 31k-node void (VoidFill
// tests), under a quarter of SRTM's 1 m height step, in 141 sweeps on
// N57E011's 96k void nodes, where 1e-9 m ran the two finest levels to the
// 400-sweep cap.
constexpr double kConvergedMetres = 1e-3;
constexpr double kOverRelaxation = 1.7;  // successive over-relaxation factor

// Sweeps only the unknown nodes, in row-major order (the same Gauss-Seidel
// order as a sweep over the whole grid, at the cost of the voids alone).
void RelaxUnknowns(std::span<double> z, const std::vector<uint8_t>& known, int nx, int ny) {
  std::vector<size_t> unknown;
  for (size_t k = 0; k < known.size(); ++k)
    if (!known[k]) unknown.push_back(k);
  for (int sweep = 0; sweep < kMaxSweepsPerLevel; ++sweep) {
    double maxChange = 0.0;
    for (size_t k : unknown) {
      const int i = static_cast<int>(k % static_cast<size_t>(nx));
      const int j = static_cast<int>(k / static_cast<size_t>(nx));
      double sum = 0.0;
      int count = 0;
      if (i > 0) sum += z[k - 1], ++count;
      if (i + 1 < nx) sum += z[k + 1], ++count;
      if (j > 0) sum += z[k - nx], ++count;
      if (j + 1 < ny) sum += z[k + nx], ++count;
      if (count == 0) continue;
      double change = kOverRelaxation * (sum / count - z[k]);
      maxChange = std::max(maxChange, std::abs(change));
      z[k] += change;
    }
    if (maxChange < kConvergedMetres) break;
  }
}

// Fills unknown nodes of z in place. Precondition: at least one node is known.
void FillLevel(std::span<double> z, const std::vector<uint8_t>& known, int nx, int ny) {
  bool anyUnknown = false;
  for (uint8_t k : known) anyUnknown |= !k;
  if (!anyUnknown) return;

  if (nx <= 2 && ny <= 2) {
    double sum = 0.0;
    int count = 0;
    for (size_t k = 0; k < z.size(); ++k)
      if (known[k]) sum += z[k], ++count;
    for (size_t k = 0; k < z.size(); ++k)
      if (!known[k]) z[k] = sum / count;
    return;
  }

  // Pull: average the known nodes of each 2 x 2 block into the coarser level.
  int cnx = (nx + 1) / 2, cny = (ny + 1) / 2;
  std::vector<double> cz(static_cast<size_t>(cnx) * cny, 0.0);
  std::vector<uint8_t> cknown(cz.size(), 0);
  for (int cj = 0; cj < cny; ++cj) {
    for (int ci = 0; ci < cnx; ++ci) {
      double sum = 0.0;
      int count = 0;
      for (int dj = 0; dj < 2; ++dj) {
        for (int di = 0; di < 2; ++di) {
          int i = 2 * ci + di, j = 2 * cj + dj;
          if (i >= nx || j >= ny) continue;
          size_t k = static_cast<size_t>(j) * nx + i;
          if (known[k]) sum += z[k], ++count;
        }
      }
      if (count > 0) {
        cz[static_cast<size_t>(cj) * cnx + ci] = sum / count;
        cknown[static_cast<size_t>(cj) * cnx + ci] = 1;
      }
    }
  }
  FillLevel(cz, cknown, cnx, cny);

  // Push: unknown fine nodes start from the coarse level, interpolated
  // bilinearly (coarse node (ci, cj) sits at fine (2 ci + 0.5, 2 cj + 0.5)), then relax.
  auto coarseAt = [&](int ci, int cj) {
    ci = std::clamp(ci, 0, cnx - 1);
    cj = std::clamp(cj, 0, cny - 1);
    return cz[static_cast<size_t>(cj) * cnx + ci];
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      size_t k = static_cast<size_t>(j) * nx + i;
      if (known[k]) continue;
      double fx = (i - 0.5) / 2.0, fy = (j - 0.5) / 2.0;
      int ci = static_cast<int>(std::floor(fx)), cj = static_cast<int>(std::floor(fy));
      double tx = fx - ci, ty = fy - cj;
      z[k] = (coarseAt(ci, cj) * (1 - tx) + coarseAt(ci + 1, cj) * tx) * (1 - ty) +
             (coarseAt(ci, cj + 1) * (1 - tx) + coarseAt(ci + 1, cj + 1) * tx) * ty;
    }
  RelaxUnknowns(z, known, nx, ny);
}

// Fills the NaN nodes marked in `outside` ring by ring outward from the data:
// each node of a ring takes the mean of its 4-neighbours that already have a
// height (data or an inner ring), so every fill is a weighted mean of the data
// bordering its void.
void ExtendOutward(ControlGrid& grid, const std::vector<uint8_t>& outside) {
  const int nx = grid.nx, ny = grid.ny;
  BigVector<double>& z = grid.z;
  BigVector<uint8_t> queued(z.size(), 0);
  std::vector<size_t> ring, next;
  auto forNeighbours = [&](size_t k, auto&& f) {
    const int i = static_cast<int>(k % static_cast<size_t>(nx));
    const int j = static_cast<int>(k / static_cast<size_t>(nx));
    if (i > 0) f(k - 1);
    if (i + 1 < nx) f(k + 1);
    if (j > 0) f(k - nx);
    if (j + 1 < ny) f(k + nx);
  };
  for (size_t k = 0; k < z.size(); ++k) {
    if (!outside[k] || !std::isnan(z[k])) continue;
    bool touchesData = false;
    forNeighbours(k, [&](size_t q) { touchesData |= !std::isnan(z[q]); });
    if (touchesData) ring.push_back(k), queued[k] = 1;
  }
  std::vector<double> value;
  while (!ring.empty()) {
    value.assign(ring.size(), 0.0);
    next.clear();
    for (size_t r = 0; r < ring.size(); ++r) {
      double sum = 0.0;
      int count = 0;
      forNeighbours(ring[r], [&](size_t q) {
        if (!std::isnan(z[q])) {
          sum += z[q], ++count;
        } else if (outside[q] && !queued[q]) {
          queued[q] = 1;
          next.push_back(q);
        }
      });
      value[r] = sum / count;
    }
    for (size_t r = 0; r < ring.size(); ++r) z[ring[r]] = value[r];
    ring.swap(next);
  }
}

}  // namespace

VoidFillReport FillVoids(ControlGrid& grid, const std::vector<uint8_t>& outside) {
  size_t voids = 0;
  for (double v : grid.z) voids += std::isnan(v);
  if (voids == 0 || voids == grid.z.size()) return {0, grid.z.size()};
  ExtendOutward(grid, outside);
  FillVoids(grid);
  return {voids, grid.z.size()};
}

VoidFillReport FillVoids(ControlGrid& grid) {
  VoidFillReport report;
  report.totalNodes = grid.z.size();
  for (double z : grid.z) report.voidNodes += !std::isfinite(z);
  if (report.voidNodes == 0 || report.voidNodes == report.totalNodes) return report;
  std::vector<uint8_t> known(grid.z.size());
  for (size_t k = 0; k < grid.z.size(); ++k) {
    known[k] = std::isfinite(grid.z[k]) ? 1 : 0;
    if (!known[k]) grid.z[k] = 0.0;
  }
  FillLevel(grid.z, known, grid.nx, grid.ny);
  return report;
}

}  // namespace penrelief::terrain
