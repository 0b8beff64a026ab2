// The mesh as PLY (binary little-endian): vertex properties x y z nx ny nz u v,
// positions in metres relative to the origin stated in the header comments.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "render/mesh/surface_mesh.h"

namespace penrelief::mesh {

// Encodes the mesh; each entry of `comments` becomes a header comment line.
std::string EncodePly(const SurfaceMesh& mesh, const std::vector<std::string>& comments);

// Decodes a PLY written by EncodePly (for tests and tools); the origin comes
// back from the "origin" comment. Throws a data Error naming `name` on bad input.
SurfaceMesh DecodePly(std::string_view bytes, const std::string& name);

}  // namespace penrelief::mesh
