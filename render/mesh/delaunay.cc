// The only translation unit that includes CGAL (it is header-heavy): the 2D
// Delaunay triangulation the paper builds from the tessellated vertices.
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Projection_traits_xy_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "render/mesh/tessellate.h"

namespace penrelief::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Traits = CGAL::Projection_traits_xy_3<Kernel>;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<uint32_t, Traits>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_2<Traits, Tds>;

}  // namespace

BigVector<std::array<uint32_t, 3>> DelaunayTriangulateXY(std::span<const glm::dvec3> points) {
  std::vector<std::pair<Kernel::Point_3, uint32_t>> input;
  input.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    input.emplace_back(Kernel::Point_3(points[i].x, points[i].y, points[i].z),
                       static_cast<uint32_t>(i));
  Delaunay dt;
  dt.insert(input.begin(), input.end());
  BigVector<std::array<uint32_t, 3>> tris;
  tris.reserve(dt.number_of_faces());
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f)
    tris.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
  return tris;
}

}  // namespace penrelief::mesh
