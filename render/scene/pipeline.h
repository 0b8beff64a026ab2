// The stages from a scene to a mesh, run in order with their timings. Each
// stage is a pure function elsewhere; this only sequences them.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "render/lines/drawing.h"
#include "render/mesh/data_edge.h"
#include "render/mesh/surface_mesh.h"
#include "render/mesh/tessellate.h"
#include "render/scene/scene.h"
#include "render/terrain/camera.h"
#include "render/terrain/dem.h"
#include "render/terrain/terrain.h"

namespace penrelief::scene {

struct StageTimes {
  double ingest = 0.0;        // open, crop, resample, fill voids
  double surface = 0.0;       // control net to B-spline surface
  double tessellation = 0.0;  // planning and sampling the surface
  double topology = 0.0;      // connecting the samples, culling, adjacency
  double Total() const { return ingest + surface + tessellation + topology; }
};

struct MeshJob {
  terrain::DemInfo dem;
  terrain::Camera camera;
  terrain::TerrainModel terrain;
  mesh::SurfaceMesh mesh;  // empty when the view sees no terrain
  mesh::TessellationStats tessellation;
  StageTimes times;
  std::vector<std::string> warnings;
};

// Opens the scene's DEM and builds the terrain model and mesh for its view.
MeshJob BuildMeshJob(const Scene& scene);
// The same over `dem`, already open as scene.dem names it (the preview keeps
// one open across refreshes).
MeshJob BuildMeshJob(const Scene& scene, const terrain::Dem& dem);

struct DrawingJob {
  MeshJob mesh;
  lines::StrokeDrawing drawing;
  std::vector<std::string> warnings;
};

// A drawing job from its parts, with the warnings the scene's style calls for.
DrawingJob AssembleDrawingJob(const Scene& scene, MeshJob mesh, lines::StrokeDrawing drawing);

// BuildMeshJob then DrawStrokes.
DrawingJob BuildDrawingJob(const Scene& scene);

}  // namespace penrelief::scene
