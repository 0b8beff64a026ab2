// Where the bundled machines, scenes and DEMs live. An installed penrelief
// keeps them in PREFIX/share/penrelief beside PREFIX/bin; a build tree mirrors
// that layout (BUILD/share/penrelief). Found from the running binary
// (/proc/self/exe), so a moved prefix still works; no source path is compiled in.
#pragma once

#include <filesystem>
#include <string>

namespace penrelief {

// The data folder: $PENRELIEF_DATA when set (it must hold machines/), else
// the nearest share/penrelief in the binary's folder's parents (up to three
// levels: PREFIX/bin, BUILD/app, BUILD/tests/room). Throws a data Error naming
// where it looked when there is none.
std::filesystem::path DataDir();

// A file in the data folder, e.g. DataPath("machines/grbl_servo_a4.toml").
std::string DataPath(const std::string& relative);

// The rule above, given the binary's path and the environment's value (empty:
// unset); used by DataDir and its tests.
std::filesystem::path FindDataDir(const std::filesystem::path& executable,
                                  const std::string& environment);

}  // namespace penrelief
