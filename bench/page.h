// Writing a bench's page (docs/bench/NAME.md): a header naming the bench, the
// command, the machine and its load, then what the bench emitted.
#pragma once

#include <string>

#include "bench/bench.h"

namespace penrelief::bench {

struct PageHeader {
  std::string name;        // the bench, as --only names it
  std::string title;       // the page's heading
  std::string what;        // what it measures, a sentence or two
  std::string loadBefore;  // LoadAverage() when the bench started
};

// "CPU model, N logical CPUs, M GiB", from /proc.
std::string MachineLine();
// /proc/loadavg's 1-minute figure: other jobs share the machine's cores.
std::string LoadAverage();
// Writes OUT/NAME.md: the header, then the page's body.
void WritePage(const Options& opt, const PageHeader& header);

}  // namespace penrelief::bench
