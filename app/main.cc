// penrelief: pen-and-ink terrain illustration from real elevation data
// (Mower 2010), drawn on pen plotters. One file per subcommand; each is a
// thin shell over the libraries.
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "app/cli.h"
#include "app/version.h"
#include "core/error.h"
#include "core/safe_text.h"

#if PENRELIEF_MIMALLOC
#include <mimalloc.h>

namespace {
// The heap in 2 MiB pages (transparent huge pages): one fault where 512 small
// ones were. mimalloc reads this as it starts, before any library's
// constructor, so it is set from the executable's preinit array, which runs
// before them all.
void HeapOnHugePages(int, char**, char**) {
  mi_option_set_enabled(mi_option_large_os_pages, true);
}
__attribute__((section(".preinit_array"),
               used)) void (*const kHeapOnHugePages)(int, char**, char**) = &HeapOnHugePages;
}  // namespace
#endif

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "-h" || args[0] == "--help" || args[0] == "help") {
    std::fputs(penrelief::app::UsageText().c_str(), args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version" || args[0] == "-V") {
    const std::string commit = PENRELIEF_COMMIT;
    std::printf("penrelief %s (%s)\n", PENRELIEF_VERSION,
                commit == "unknown" ? "not built from a git checkout" : ("git " + commit).c_str());
    return 0;
  }
  std::string command = args[0];
  args.erase(args.begin());
  try {
    for (const penrelief::app::Command& c : penrelief::app::Commands())
      if (c.spec().name == command) {
        const int rc = c.run(args);
        // A command has closed and renamed its outputs and joined its threads
        // when it returns; the libraries' teardown at exit (GDAL's drivers,
        // PROJ's database, sqlite, every static) only frees memory the kernel
        // takes back anyway, and cost 5-8 ms a render.
        std::fflush(nullptr);
        std::_Exit(rc);
      }
    std::fprintf(stderr, "penrelief: unknown command %s; penrelief --help lists them\n",
                 penrelief::Quote(command).c_str());
    return 2;
  } catch (const penrelief::app::HelpRequested& h) {
    std::fputs(h.text.c_str(), stdout);
    return 0;
  } catch (const penrelief::Error& e) {
    // Whatever a message quotes, it prints as one line without terminal controls.
    std::fprintf(stderr, "penrelief: error: %s\n", penrelief::OneLine(e.what()).c_str());
    return e.exitCode();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "penrelief: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "penrelief: internal error: %s\n", penrelief::OneLine(e.what()).c_str());
    return 1;
  }
}
