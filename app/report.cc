#include "app/report.h"

#include <cstdio>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"

#include "render/mesh/mesh_metrics.h"

namespace penrelief::app {

void WriteHachureReport(JsonWriter& w, const lines::HachureStats& s) {
  w.Key("hachures").BeginObject();
  w.Key("seeds_lifted").Int(static_cast<int64_t>(s.seedsTried));
  w.Key("lines").Int(static_cast<int64_t>(s.lines));
  w.Key("dropped_short").Int(static_cast<int64_t>(s.dropped));
  w.Key("steps").Int(static_cast<int64_t>(s.steps));
  w.Key("length_mm").Number(s.lengthMm, 1);
  w.Key("seconds").Number(s.seconds, 4);
  w.EndObject();
}

void WriteContourReport(JsonWriter& w, const lines::ContourStats& s) {
  w.Key("contour_generator").BeginObject();
  w.Key("grid_points").Int(static_cast<int64_t>(s.gridPoints));
  w.Key("crossings").Int(static_cast<int64_t>(s.crossings));
  w.Key("chains").Int(static_cast<int64_t>(s.chains));
  w.Key("seconds").Number(s.seconds, 4);
  w.EndObject();
}

void WriteSkeletonReport(JsonWriter& w, const lines::SkeletonStats& s) {
  w.Key("skeleton").BeginObject();
  w.Key("samples").Int(static_cast<int64_t>(s.samples));
  w.Key("valley_lines").Int(static_cast<int64_t>(s.valleyLines));
  w.Key("ridge_lines").Int(static_cast<int64_t>(s.ridgeLines));
  w.Key("river_lines").Int(static_cast<int64_t>(s.riverLines));
  w.Key("seconds").Number(s.seconds, 4);
  w.EndObject();
}

void PrintWarnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::fprintf(stderr, "penrelief: warning: %s\n", w.c_str());
}

void WriteTerrainReport(JsonWriter& w, const scene::MeshJob& job) {
  const terrain::DemInfo& d = job.dem;
  w.Key("dem").BeginObject();
  w.Key("path").String(d.path);
  w.Key("driver").String(d.driver);
  w.Key("size_px").BeginArray().Int(d.width).Int(d.height).EndArray();
  w.Key("source_crs").String(d.sourceCrsName);
  w.Key("crs").String(d.crsName);
  w.Key("reprojected").Bool(d.reprojected);
  w.Key("vertical_unit").String(d.verticalUnit);
  w.Key("vertical_unit_source").String(d.verticalUnitSource);
  w.Key("spike_cells").Int(static_cast<int64_t>(d.spikeCells));
  w.Key("spikes_dropped").Bool(d.spikesDropped);
  w.Key("metres_per_unit").Number(d.metresPerUnit, 7);
  w.Key("z_range_m").BeginArray().Number(d.zMinM, 2).Number(d.zMaxM, 2).EndArray();
  w.Key("resolution_m").Number(d.resolutionM, 3);
  w.Key("overview_resolutions_m").BeginArray();
  for (double r : d.overviewResolutionsM) w.Number(r, 3);
  w.EndArray();
  w.Key("mosaic_tiles").Int(d.mosaicTiles);
  w.Key("missing_files").BeginArray();
  for (const std::string& f : d.missingFiles) w.String(f);
  w.EndArray();
  w.EndObject();

  const terrain::ControlGrid& g = job.terrain.grid;
  w.Key("control_grid").BeginObject();
  w.Key("nx").Int(g.nx);
  w.Key("ny").Int(g.ny);
  w.Key("spacing_m").Number(g.spacing, 3);
  w.Key("levels").Int(job.terrain.levelsUsed);
  w.Key("node_px").Number(job.terrain.nodePx, 3);
  w.Key("origin_crs").BeginArray().Number(g.origin.x, 3).Number(g.origin.y, 3).EndArray();
  w.Key("void_nodes_filled").Int(static_cast<int64_t>(job.terrain.voids.voidNodes));
  w.Key("void_fraction_in_view").Number(job.terrain.voidFractionInView, 4);
  const terrain::ReadReport& read = job.terrain.read;
  w.Key("read_from").String(read.level);
  w.Key("read_resolution_m").Number(read.readResolutionM, 3);
  w.Key("source_cells_read").Int(static_cast<int64_t>(read.cellsRead));
  w.EndObject();

  const mesh::SurfaceMesh& m = job.mesh;
  const mesh::TessellationStats& t = job.tessellation;
  w.Key("mesh").BeginObject();
  w.Key("origin_crs").BeginArray().Number(m.originXY.x, 3).Number(m.originXY.y, 3).EndArray();
  w.Key("vertices").Int(static_cast<int64_t>(m.VertexCount()));
  w.Key("facets").Int(static_cast<int64_t>(m.FacetCount()));
  w.Key("edges").Int(static_cast<int64_t>(m.edges.size()));
  w.Key("patches").Int(t.patches);
  w.Key("patches_culled").Int(t.patchesCulled);
  w.Key("patches_capped").Int(t.patchesCapped);
  w.Key("patches_occluded").Int(t.patchesOccluded);
  w.Key("patches_merged").Int(t.patchesMerged);
  w.Key("patches_far").Int(t.patchesFar);
  w.Key("patches_measured").Int(t.patchesMeasured);
  w.Key("patches_unjittered").Int(t.patchesUnjittered);
  w.Key("facets_culled").Int(static_cast<int64_t>(t.facetsCulled));
  w.Key("facets_hidden").Int(static_cast<int64_t>(t.facetsHidden));
  w.EndObject();
}

void WriteEdgeDirections(JsonWriter& w, const mesh::SurfaceMesh& m) {
  mesh::DirectionHistogram hist = mesh::EdgeDirectionHistogram(m);
  w.Key("edge_direction_bins_deg").Int(15);
  w.Key("edge_directions").BeginArray();
  for (size_t c : hist) w.Int(static_cast<int64_t>(c));
  w.EndArray();
  w.Key("diagonal_balance").Number(mesh::DiagonalBalance(m), 4);
}

void WriteStageTimes(JsonWriter& w, const scene::StageTimes& times) {
  w.Key("ingest").Number(times.ingest, 4);
  w.Key("surface").Number(times.surface, 4);
  w.Key("tessellation").Number(times.tessellation, 4);
  w.Key("topology").Number(times.topology, 4);
  w.Key("total").Number(times.Total(), 4);
}

void WriteWarnings(JsonWriter& w, const std::vector<std::string>& warnings) {
  w.Key("warnings").BeginArray();
  for (const std::string& s : warnings) w.String(s);
  w.EndArray();
}

void CheckOutputPaths(const std::vector<std::pair<std::string, std::string>>& outputs) {
  for (size_t i = 0; i < outputs.size(); ++i) {
    const auto& [path, what] = outputs[i];
    if (path.empty()) continue;
    CheckOutputPath(path, what);
    for (size_t j = 0; j < i; ++j)
      if (!outputs[j].first.empty() &&
          std::filesystem::absolute(outputs[j].first).lexically_normal() ==
              std::filesystem::absolute(path).lexically_normal())
        ThrowUsage(path + ": named for both " + outputs[j].second + " and " + what);
  }
}

}  // namespace penrelief::app
