// Pieces of the stats JSON and console output shared by the subcommands.
#pragma once

#include <string>
#include <vector>

#include "core/json.h"
#include "render/scene/pipeline.h"

namespace penrelief::app {

// The hachure stage's counts ("hachures": seeds, lines, dropped, steps, length).
void WriteHachureReport(JsonWriter& w, const lines::HachureStats& stats);
// The smooth silhouettes' figures (render/lines/contour_generator.h).
void WriteContourReport(JsonWriter& w, const lines::ContourStats& s);
// The skeletal lines' figures (render/lines/skeleton.h).
void WriteSkeletonReport(JsonWriter& w, const lines::SkeletonStats& s);

// Prints each warning as one "penrelief: warning: ..." line on stderr.
void PrintWarnings(const std::vector<std::string>& warnings);

// Writes "dem", "control_grid" and "mesh" members describing a mesh job.
void WriteTerrainReport(JsonWriter& w, const scene::MeshJob& job);

// Writes the mesh's edge-direction histogram and diagonal balance (a
// tessellation diagnostic: the mesh stats have it, the drawing's do not).
void WriteEdgeDirections(JsonWriter& w, const mesh::SurfaceMesh& mesh);

// Writes the ingest/surface/tessellation/topology members and their total.
void WriteStageTimes(JsonWriter& w, const scene::StageTimes& times);

void WriteWarnings(JsonWriter& w, const std::vector<std::string>& warnings);

// Checks each (path, what) output before any work: its folder exists and is
// writable, and no two outputs share a path. Empty paths are skipped.
void CheckOutputPaths(const std::vector<std::pair<std::string, std::string>>& outputs);

}  // namespace penrelief::app
