#include "core/data_dir.h"

#include <cstdlib>
#include <system_error>

#include "core/error.h"

namespace penrelief {

namespace {

namespace fs = std::filesystem;

// A data folder holds the machine profiles; that is what the defaults need.
bool HoldsData(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "machines", ec);
}

}  // namespace

fs::path FindDataDir(const fs::path& executable, const std::string& environment) {
  if (!environment.empty()) {
    if (!HoldsData(environment))
      ThrowData("PENRELIEF_DATA=" + environment +
                ": not penrelief's data folder (it has no machines/ folder)");
    return environment;
  }
  std::string looked;
  fs::path dir = executable.parent_path();
  for (int level = 0; level < 3 && !dir.empty(); ++level) {
    fs::path candidate = dir.parent_path() / "share" / "penrelief";
    if (HoldsData(candidate)) return candidate;
    looked += (looked.empty() ? "" : ", ") + candidate.string();
    if (dir == dir.parent_path()) break;
    dir = dir.parent_path();
  }
  ThrowData("cannot find penrelief's bundled data (machines/, scenes/, data/): looked in " +
            looked + "; set PENRELIEF_DATA to its folder");
}

fs::path DataDir() {
  std::error_code ec;
  fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) ThrowData("cannot find penrelief's bundled data: /proc/self/exe: " + ec.message());
  const char* env = std::getenv("PENRELIEF_DATA");
  return FindDataDir(self, env ? env : "");
}

std::string DataPath(const std::string& relative) {
  return (DataDir() / relative).string();
}

}  // namespace penrelief
