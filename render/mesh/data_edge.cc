#include "render/mesh/data_edge.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace penrelief::mesh {

void CutOutside(SurfaceMesh& mesh, const terrain::TerrainModel& model) {
  if (model.outsideNodes == 0 || mesh.Empty()) return;
  const terrain::ControlGrid& g = model.grid;
  auto outsideAt = [&](glm::dvec3 p) {
    const glm::ivec2 n = g.NearestNode(glm::dvec2(p) + mesh.originXY);
    return model.outside[static_cast<size_t>(n.y) * g.nx + n.x] != 0;
  };
  BigVector<uint8_t> drop(mesh.triangles.size());
  bool any = false;
  for (size_t f = 0; f < drop.size(); ++f) {
    const auto& t = mesh.triangles[f];
    drop[f] = outsideAt((mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0);
    any = any || drop[f];
  }
  if (any) DropFacets(mesh, drop);
}

void MarkDataEdge(SurfaceMesh& mesh, const terrain::TerrainModel& model) {
  mesh.dataEdge.clear();
  const terrain::ControlGrid& g = model.grid;
  const std::array<bool, 4>& side = model.sideAtDataEdge;
  if (mesh.Empty() || g.Empty() ||
      (model.outsideNodes == 0 && !side[0] && !side[1] && !side[2] && !side[3]))
    return;
  mesh.dataEdge.assign(mesh.positions.size(), 0);
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    glm::dvec2 crs = glm::dvec2(mesh.positions[v]) + mesh.originXY;
    const glm::dvec2 f = g.IndexAt(crs);
    const double fi = f.x, fj = f.y;
    constexpr double kOnSide = 1e-6;
    bool edge = (side[0] && fi <= kOnSide) || (side[1] && fi >= g.nx - 1 - kOnSide) ||
                (side[2] && fj <= kOnSide) || (side[3] && fj >= g.ny - 1 - kOnSide);
    if (!edge && model.outsideNodes > 0) {
      const int i0 = std::max(0, static_cast<int>(std::floor(fi)) - 1);
      const int j0 = std::max(0, static_cast<int>(std::floor(fj)) - 1);
      const int i1 = std::min(g.nx - 1, static_cast<int>(std::ceil(fi)) + 1);
      const int j1 = std::min(g.ny - 1, static_cast<int>(std::ceil(fj)) + 1);
      for (int j = j0; j <= j1 && !edge; ++j)
        for (int i = i0; i <= i1 && !edge; ++i)
          edge = model.outside[static_cast<size_t>(j) * g.nx + i] != 0;
    }
    mesh.dataEdge[v] = edge ? 1 : 0;
  }
}

}  // namespace penrelief::mesh
