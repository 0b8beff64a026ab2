// penrelief mesh: the terrain model alone, as PLY, a shaded preview and stats.
#include <cstdio>

#include "app/cli.h"
#include "app/report.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/format.h"
#include "core/json.h"
#include "core/png_io.h"
#include "core/timer.h"
#include "render/mesh/mesh_metrics.h"
#include "render/mesh/ply.h"
#include "render/mesh/raster.h"
#include "render/scene/pipeline.h"

namespace penrelief::app {

CommandSpec MeshSpec() {
  CommandSpec spec{
      "mesh", "penrelief mesh SCENE.toml -o mesh.ply [--png shaded.png] [--stats stats.json]",
      1,      {"-o", "--png", "--stats"},
      {},     {{"--output", "-o"}}};
  spec.brief = "build a scene's terrain mesh as PLY";
  spec.summary = "Build the scene's terrain mesh; write it as PLY, a shaded preview and stats.";
  spec.Describe("-o", "the mesh (binary PLY), required", "", "OUT.ply")
      .Describe("--png", "a shaded preview of the mesh", "", "OUT.png")
      .Describe("--stats", "stage timings and the measured tessellation error (JSON)", "",
                "OUT.json");
  return spec;
}

int RunMesh(const std::vector<std::string>& argv) {
  const CommandSpec spec = MeshSpec();
  ParsedArgs args = ParseArgs(spec, argv);
  std::optional<std::string> out = args.Value("-o"), png = args.Value("--png"),
                             statsPath = args.Value("--stats");
  if (!out) ThrowUsage("mesh: -o mesh.ply is required; usage: " + spec.usage);
  // Refuse bad output paths before any work is done.
  CheckOutputPaths({{*out, "the mesh"},
                    {png.value_or(""), "the shaded preview"},
                    {statsPath.value_or(""), "the stats"}});

  scene::Scene scene = scene::LoadScene(args.positional[0]);
  scene::MeshJob job = scene::BuildMeshJob(scene);
  PrintWarnings(job.warnings);

  std::vector<std::string> comments = {
      "penrelief mesh of " + scene.path, "crs " + job.dem.crsName,
      "units metres east, north, up relative to the origin; z times vertical exaggeration " +
          FormatNumber(scene.view.verticalExaggeration)};
  // Every output is encoded before any is written, so a failure leaves none behind.
  std::string ply = mesh::EncodePly(job.mesh, comments);

  Timer timer;
  std::optional<mesh::DepthRaster> raster;
  if (png) raster = mesh::RasterizeDepth(job.mesh, job.camera, 2, true);
  double rasterSeconds = timer.Lap();
  std::string pngBytes;
  if (png) pngBytes = EncodePng(mesh::ShadeMesh(job.mesh, *raster, 315.0, 45.0));
  std::string stats;

  if (statsPath) {
    mesh::TessellationError all;
    if (job.terrain.surface)
      all = mesh::MeasureTessellationError(job.mesh, *job.terrain.surface, job.camera);
    mesh::ViewMeasure seen = mesh::MeasureMeshInView(
        job.mesh, job.terrain.surface ? &*job.terrain.surface : nullptr, job.camera);
    const mesh::TessellationError& err = seen.seenError;
    double errorSeconds = timer.Lap();
    JsonWriter w;
    w.BeginObject();
    w.Key("scene").String(scene.path);
    WriteTerrainReport(w, job);
    w.Key("mesh_directions").BeginObject();
    WriteEdgeDirections(w, job.mesh);
    w.EndObject();
    w.Key("timings_s").BeginObject();
    WriteStageTimes(w, job.times);
    w.Key("depth_raster").Number(rasterSeconds, 4);
    w.Key("measure_error").Number(errorSeconds, 4);
    w.EndObject();
    w.Key("tessellation_error_px").BeginObject();
    w.Key("max").Number(err.maxPx, 4);
    w.Key("mean").Number(err.meanPx, 4);
    w.Key("samples").Int(static_cast<int64_t>(err.samples));
    w.Key("over").String("seen facets");
    w.Key("max_all_facets").Number(all.maxPx, 4);
    w.EndObject();
    w.Key("covered_pixels").Int(static_cast<int64_t>(seen.coveredPixels));
    w.Key("facets_per_covered_pixel").Number(seen.FacetsPerCoveredPixel(), 3);
    WriteWarnings(w, job.warnings);
    w.EndObject();
    stats = w.str();
  }
  WriteFileAtomic(*out, ply);
  if (png) WriteFileAtomic(*png, pngBytes);
  if (statsPath) WriteFileAtomic(*statsPath, stats);
  std::printf("penrelief mesh: %zu vertices, %zu facets in %.3f s -> %s\n", job.mesh.VertexCount(),
              job.mesh.FacetCount(), job.times.Total(), out->c_str());
  return 0;
}

}  // namespace penrelief::app
