// The stages from a scene to a mesh, run in order with their timings. Each
// stage is a pure function elsewhere; this only sequences them.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/contour_generator.h"
#include "render/dem.h"
#include "render/hachures.h"
#include "render/scene.h"
#include "render/strokes.h"
#include "render/surface_mesh.h"
#include "render/terrain.h"
#include "render/tessellate.h"
#include "render/visibility.h"

namespace penrelief {

struct StageTimes {
  double ingest = 0.0;        // open, crop, resample, fill voids
  double surface = 0.0;       // control net to B-spline surface
  double tessellation = 0.0;  // planning and sampling the surface
  double topology = 0.0;      // connecting the samples, culling, adjacency
  double Total() const { return ingest + surface + tessellation + topology; }
};

struct MeshJob {
  DemInfo dem;
  Camera camera;
  TerrainModel terrain;
  SurfaceMesh mesh;  // empty when the view sees no terrain
  TessellationStats tessellation;
  StageTimes times;
  std::vector<std::string> warnings;
};

// Opens the scene's DEM and builds the terrain model and mesh for its view.
MeshJob BuildMeshJob(const Scene& scene);
// The same over `dem`, already open as scene.dem names it (the preview keeps
// one open across refreshes).
MeshJob BuildMeshJob(const Scene& scene, const Dem& dem);

struct DrawingTimes {
  double mask = 0.0;         // depth raster of the surface
  double silhouettes = 0.0;  // facing, silhouette edges, chaining
  double formLines = 0.0;    // drainage, widths, chaining
  double visibility = 0.0;   // clipping against the mask
  double skeleton = 0.0;     // valley and ridge lines (style.skeleton)
  double Total() const { return mask + silhouettes + formLines + visibility + skeleton; }
};

// The strokes drawn on one mesh for one camera.
struct StrokeDrawing {
  StrokeSet candidates;  // every stroke on the surface, world space
  StrokeSet visible;     // visible pieces with page coordinates
  FormLineStats formLines;
  HachureStats hachures;   // style.method = "hachures" only
  SkeletonStats skeleton;  // style.skeleton = true
  ContourStats contour;    // the smooth silhouettes (hachures with style.silhouettes = "contour")
  ClipStats clip;
  DrawingTimes times;
};

// Silhouettes and form lines of a mesh, clipped to what the camera sees.
StrokeDrawing DrawStrokes(const SurfaceMesh& mesh, const Camera& camera, const StyleParams& style,
                          const MaskParams& mask);

struct DrawingJob {
  MeshJob mesh;
  StrokeDrawing drawing;
  std::vector<std::string> warnings;
};

// The same against a mask made elsewhere (say on the GPU); times.mask is left 0.
StrokeDrawing DrawStrokes(const SurfaceMesh& mesh, const Camera& camera, const StyleParams& style,
                          const VisibilityMask& mask);

// A drawing job from its parts, with the warnings the scene's style calls for.
DrawingJob AssembleDrawingJob(const Scene& scene, MeshJob mesh, StrokeDrawing drawing);

// BuildMeshJob then DrawStrokes.
DrawingJob BuildDrawingJob(const Scene& scene);

}  // namespace penrelief
