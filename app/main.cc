// penrelief: pen-and-ink terrain illustration from real elevation data
// (Mower 2010), drawn on pen plotters. One file per subcommand; each is a
// thin shell over the libraries.
#include <cstdio>
#include <new>
#include <string>
#include <vector>

#include "app/cli.h"
#include "core/error.h"

namespace {

const char* kUsage =
    "usage: penrelief COMMAND ...\n"
    "  mesh SCENE.toml -o mesh.ply [--png shaded.png] [--stats stats.json]\n"
    "      build the scene's terrain mesh; write it as PLY, a shaded preview and stats\n";

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "-h" || args[0] == "--help" || args[0] == "help") {
    std::fputs(kUsage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  std::string command = args[0];
  args.erase(args.begin());
  try {
    if (command == "mesh") return penrelief::RunMesh(args);
    std::fprintf(stderr, "penrelief: unknown command '%s'\n%s", command.c_str(), kUsage);
    return 2;
  } catch (const penrelief::Error& e) {
    std::fprintf(stderr, "penrelief: error: %s\n", e.what());
    return e.exitCode();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "penrelief: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "penrelief: internal error: %s\n", e.what());
    return 1;
  }
}
