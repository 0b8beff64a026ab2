// Pieces of the stats JSON and console output shared by the subcommands.
#pragma once

#include <string>
#include <vector>

#include "core/json.h"
#include "render/pipeline.h"

namespace penrelief {

// Prints each warning as one "penrelief: warning: ..." line on stderr.
void PrintWarnings(const std::vector<std::string>& warnings);

// "%g" formatting for messages.
std::string FormatNumber(double v);

// Writes "dem", "control_grid" and "mesh" members describing a mesh job.
void WriteTerrainReport(JsonWriter& w, const MeshJob& job);

// Writes the ingest/surface/tessellation/topology members and their total.
void WriteStageTimes(JsonWriter& w, const StageTimes& times);

void WriteWarnings(JsonWriter& w, const std::vector<std::string>& warnings);

}  // namespace penrelief
