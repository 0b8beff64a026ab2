// Hostile-input benchmarks (issue 14): toolpath time for inputs whose ends
// coincide by the thousand or whose segments are long diagonals, against the
// targets the issue sets. Times are wall clock, medians of --runs runs.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "bench/bench.h"
#include "core/timer.h"
#include "machine/profile.h"
#include "toolpath/svg_input.h"
#include "toolpath/toolpath.h"

namespace penrelief::bench {
namespace {

const char* kHead =
    "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" "
    "width=\"200mm\" height=\"200mm\" viewBox=\"0 0 200 200\">\n";

std::string Copies(int n) {
  std::string s = kHead;
  for (int i = 0; i < n; ++i) s += "<path d=\"M 20 20 L 100 60 L 180 180\"/>\n";
  return s + "</svg>\n";
}

std::string Star(int rays) {
  std::string s = kHead;
  char buf[128];
  for (int i = 0; i < rays; ++i) {
    const double a = 2 * std::numbers::pi * i / rays;
    std::snprintf(buf, sizeof buf, "<line x1=\"100\" y1=\"100\" x2=\"%.6f\" y2=\"%.6f\"/>\n",
                  100 + 90 * std::cos(a), 100 + 90 * std::sin(a));
    s += buf;
  }
  return s + "</svg>\n";
}

std::string Diagonals(int n) {
  std::string s = kHead;
  char buf[128];
  for (int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "<line x1=\"%.3f\" y1=\"0\" x2=\"%.3f\" y2=\"200\"/>\n", i * 0.8,
                  200 - i * 0.8);
    s += buf;
  }
  return s + "</svg>\n";
}

// 4^levels copies of one segment through nested <use>, from a file of about 1 KB.
std::string FanOut(int levels) {
  std::string s = kHead;
  s += "<defs><path id=\"l0\" d=\"M 10 10 L 20 20\"/>\n";
  for (int i = 1; i <= levels; ++i) {
    s += "<g id=\"l" + std::to_string(i) + "\">";
    for (int k = 0; k < 4; ++k)
      s += "<use xlink:href=\"#l" + std::to_string(i - 1) + "\" x=\"" + std::to_string(k * 3) +
           "\"/>";
    s += "</g>\n";
  }
  return s + "</defs><use xlink:href=\"#l" + std::to_string(levels) + "\"/>\n</svg>\n";
}

}  // namespace

void BenchHostile(const Options& opt) {
  const machine::MachineProfile m = machine::LoadMachine(machine::DefaultMachinePath());
  struct Case {
    const char* name;
    std::string svg;
    const char* target;
  } cases[] = {
      {"16,384 coincident copies", Copies(16384), "< 0.5 s"},
      {"8,192-ray star", Star(8192), "< 0.5 s"},
      {"250 diagonals (with coverage)", Diagonals(250), "< 0.2 s"},
      {"<use> fan-out to 65,536 copies", FanOut(8), "-"},
  };
  Table t({"input", "SVG KB", "lines", "total s", "target", "read s", "chain s", "coverage s",
           "greedy s"});
  for (const Case& c : cases) {
    std::vector<double> total, read, chain, coverage, greedy;
    size_t lines = 0;
    for (int k = 0; k < opt.runs; ++k) {
      const double t0 = SteadySeconds();
      toolpath::Drawing d = toolpath::ParseSvgDrawing(c.svg, c.name);
      const double t1 = SteadySeconds();
      toolpath::ToolpathParams p;
      p.optimizeSeconds = 0;
      toolpath::ToolpathResult r = toolpath::BuildPenPlan(d, m, p, false);
      total.push_back(SteadySeconds() - t0);
      read.push_back(t1 - t0);
      chain.push_back(r.stats.times.chain);
      coverage.push_back(r.stats.times.coverage);
      greedy.push_back(r.stats.times.greedy);
      lines = d.lines.size();
    }
    t.Add({c.name, Fixed(c.svg.size() / 1024.0, 1), std::to_string(lines), Fixed(Median(total), 3),
           c.target, Fixed(Median(read), 3), Fixed(Median(chain), 3), Fixed(Median(coverage), 3),
           Fixed(Median(greedy), 3)});
  }
  Emit(opt, "hostile_toolpath",
       "Hostile input: toolpath time (parse to G-code, no improvement) on " + m.name, t);
}

}  // namespace penrelief::bench
