// Pen-and-ink strokes from the TIN (Mower 2010, "Finding and Rendering
// Silhouettes" and "Drawing Form Lines with a Dense Drainage Direction Model"):
// silhouettes on edges between front- and back-facing facets, and form lines
// along each vertex's steepest-descent edge, graded in width by slope and light.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/big_vector.h"
#include "render/mesh/surface_mesh.h"
#include "render/terrain/camera.h"

namespace penrelief::lines {

// Skeleton: valley and ridge lines; Water: valley lines drawn as rivers
// (render/lines/skeleton.h).
enum class StrokeClass : uint8_t { Silhouette = 0, FormLine = 1, Skeleton = 2, Water = 3 };
constexpr int kStrokeClassCount = 4;
// "silhouettes", "form-lines", "skeleton", "water": the layers of a drawing.
inline const char* StrokeClassName(StrokeClass c) {
  switch (c) {
    case StrokeClass::Silhouette:
      return "silhouettes";
    case StrokeClass::Skeleton:
      return "skeleton";
    case StrokeClass::Water:
      return "water";
    default:
      return "form-lines";
  }
}

// Polylines with a width (points) at each vertex, in world space and, once
// clipped to what is visible, in page millimetres. Flat arrays: stroke s owns
// points [first, first + count). The width at a vertex is that of the segment
// starting there (a form line's edge has one width, its parent facet's); a
// stroke's last vertex repeats its last segment's width.
struct StrokeSet {
  struct Stroke {
    uint32_t first = 0;
    uint32_t count = 0;
    StrokeClass cls = StrokeClass::FormLine;
  };
  double pageWidthMm = 0.0;
  double pageHeightMm = 0.0;
  BigVector<Stroke> strokes;
  BigVector<glm::dvec3> world;  // local frame metres
  BigVector<glm::dvec2> page;   // page mm; empty until ClipToVisible fills it
  BigVector<float> widthPt;

  bool HasPage() const { return page.size() == world.size(); }
  // Appends a stroke from parallel arrays (page may be empty).
  void Add(StrokeClass cls, const std::vector<glm::dvec3>& pts, const std::vector<float>& widths,
           const std::vector<glm::dvec2>& pagePts = {});
};

// Runs of consecutive strokes with about equal points, one for each of the
// stage's threads where there are points enough to pay for them (at most
// `maxRuns`): run k is strokes cut[k]..cut[k + 1] - 1.
std::vector<size_t> StrokeRuns(const StrokeSet& strokes, size_t pointsPerRun, size_t maxRuns);

// Where the light comes from: the azimuth and altitude as given (the paper's
// Table 1), or the picture's upper left for whatever way the camera looks.
enum class LightMode : uint8_t { Fixed, View };

// Table 1 of the paper, plus the thresholds the method needs.
struct StyleParams {
  LightMode light = LightMode::Fixed;  // style.light
  double lightAzimuthDeg = 250.0;      // clockwise from north (Fixed)
  double lightAltitudeDeg = 45.0;      // above the horizon (View: out of the picture), [0, 90]
  double maxWidthPt = 3.0;             // MW
  double slopeWeight = 0.4;            // SW: weight of slope over shading
  double minWidthPt = 1.0;             // narrower form lines are not drawn
  double silhouetteWidthPt = 1.5;
  double minSlope = 1e-4;  // rise over run below which a vertex is a flat
};

// The cartographic convention for any camera (issue 22): light from the
// picture's upper left, as a map with north up is lit from the north-west.
// In the camera's frame it lies half way between left and up in the picture
// plane, raised `altitudeDeg` out of it towards the eye; so a map seen
// straight down is lit from azimuth 315 at that altitude, and a level
// panorama looking at azimuth A from over the viewer's left shoulder
// (A + 215.3 at 30 degrees up for 45). A unit vector towards the light.
glm::dvec3 ViewLightVector(const terrain::Camera& camera, double altitudeDeg);

// The style with its light as the world azimuth and altitude it has for this
// camera (LightMode::Fixed); a Fixed style as it is.
StyleParams LitFor(const StyleParams& style, const terrain::Camera& camera);

// Equations 2-4: W = SR MW SW + (1 - v) MW (1 - SW), with SR the slope
// angle over 90 degrees (1 is vertical) and v = max(0, n . light).
double FormLineWidth(const glm::dvec3& unitNormal, const glm::dvec3& light,
                     const StyleParams& style);

// Facet unit normals (counter-clockwise facets point up), single precision.
BigVector<glm::vec3> FacetNormals(const mesh::SurfaceMesh& mesh);

// Per facet: 1 when it faces the eye (n . (eye - centroid) > 0), else 0.
BigVector<uint8_t> FacetFacing(const mesh::SurfaceMesh& mesh, const BigVector<glm::vec3>& normals,
                               const glm::dvec3& eye);

// Silhouette edges (facets of differing facing), and the outline where the
// data ends (boundary edges between mesh.dataEdge vertices), chained into
// polylines that break where more or fewer than two such edges meet.
// Appends them to `out`.
void ExtractSilhouettes(const mesh::SurfaceMesh& mesh, const BigVector<uint8_t>& facing,
                        const StyleParams& style, StrokeSet& out);

// Only the outline where the data ends, for drawings whose silhouettes come
// from the exact surface rather than the facets.
void ExtractDataOutline(const mesh::SurfaceMesh& mesh, const StyleParams& style, StrokeSet& out);

// The drainage direction map: each vertex's sink is the neighbour with the
// steepest downhill slope (drop over horizontal distance); ties go to the
// lower vertex index. Vertices whose steepest drop is below style.minSlope
// (flats and pits) have no sink, so flow never loops (every step descends).
constexpr uint32_t kNoSink = UINT32_MAX;
BigVector<uint32_t> DrainageSinks(const mesh::SurfaceMesh& mesh,
                                  const mesh::VertexAdjacency& adjacency, double minSlope);

// The facet a drainage edge's water leaves its source on: the steeper (larger
// 1 - n.z) of the facets on either side, ties to the lower facet index.
uint32_t DrainageParentFacet(const mesh::MeshEdge& edge, const BigVector<glm::vec3>& facetNormals);

// Every drainage edge (source, sink and its parent facet's normal) before
// width grading, so widths can be re-evaluated for another style without
// rebuilding the mesh (equations 2-4 over the kept normals).
struct DrainageEdges {
  BigVector<glm::dvec3> from, to;
  BigVector<glm::vec3> normal;
};
DrainageEdges ListDrainageEdges(const mesh::SurfaceMesh& mesh,
                                const mesh::VertexAdjacency& adjacency,
                                const BigVector<glm::vec3>& facetNormals, double minSlope);

struct FormLineStats {
  size_t drainageEdges = 0;  // vertices with a sink
  size_t drawnEdges = 0;     // of those, at least minWidthPt wide
};

// Form lines: each source-sink edge is drawn with the width of the source's
// parent facet, which is the steeper (larger slope ratio) of the facets on
// either side of the drainage edge, ties to the lower facet index: water
// leaving the source runs down that facet. Edges narrower than minWidthPt are
// dropped. Edges chain along the flow; where flows join, the longest upstream
// chain continues (ties to the lower vertex index) and the others end there.
// Appends them to `out`.
void ExtractFormLines(const mesh::SurfaceMesh& mesh, const mesh::VertexAdjacency& adjacency,
                      const BigVector<glm::vec3>& facetNormals, const StyleParams& style,
                      StrokeSet& out, FormLineStats* stats = nullptr);

}  // namespace penrelief::lines
