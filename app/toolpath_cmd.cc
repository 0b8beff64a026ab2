// penrelief toolpath: a drawing (stroke dump or SVG) to G-code for a machine,
// with the plan as SVG and its statistics.
#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include "app/cli.h"
#include "app/report.h"
#include "app/toolpath_report.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json.h"
#include "core/limits.h"
#include "core/safe_text.h"
#include "render/terrain/camera.h"
#include "toolpath/strokes_json.h"
#include "toolpath/svg_input.h"

namespace penrelief::app {

namespace {

// The option that raises each input limit (core/limits.h).
constexpr const char* kMaxDepthOption = "--max-depth";
constexpr const char* kMaxUseCopiesOption = "--max-use-copies";
constexpr const char* kMaxPointsOption = "--max-points";
constexpr const char* kMaxInputOption = "--max-input-mb";

const char* OptionRaising(Limit which) {
  switch (which) {
    case Limit::Depth:
      return kMaxDepthOption;
    case Limit::UseCopies:
      return kMaxUseCopiesOption;
    case Limit::Points:
      return kMaxPointsOption;
    case Limit::InputBytes:
      return kMaxInputOption;
  }
  return "";
}

// The drawing in an SVG or stroke dump, read within `limits`; a refusal for a
// limit names the option that raises it.
toolpath::Drawing ReadDrawing(const std::string& in, const machine::MachineProfile& machine,
                              const InputLimits& limits) {
  const bool svg = in.size() >= 4 && in.compare(in.size() - 4, 4, ".svg") == 0;
  try {
    if (!svg) return toolpath::ReadStrokesJson(in, limits);
    toolpath::SvgReadOptions opt;
    opt.defaultWidthMm = machine.penWidthMm;
    opt.limits = limits;
    return toolpath::ReadSvgDrawing(in, opt);
  } catch (const LimitExceeded& e) {
    ThrowData(std::string(e.what()) + " (raise it with " + OptionRaising(e.which()) + ")");
  }
}

void WriteOrder(JsonWriter& w, const char* name, const toolpath::OrderStats& s) {
  w.Key(name).BeginObject();
  w.Key("pen_down_mm").Number(s.totals.penDownMm, 1);
  w.Key("pen_up_mm").Number(s.totals.penUpMm, 1);
  w.Key("pen_lifts").Int(s.totals.penLifts);
  w.Key("plot_time_s").Number(s.plotSeconds, 1);
  w.EndObject();
}

}  // namespace

void WriteToolpathStats(JsonWriter& w, const toolpath::ToolpathStats& s,
                        const machine::MachineProfile& m) {
  w.BeginObject();
  w.Key("machine").String(m.path);
  w.Key("pen_width_mm").Number(m.penWidthMm, 3);
  w.Key("placement_scale").Number(s.placementScale, 6);
  w.Key("input_lines").Int(s.inputLines);
  w.Key("input_segments").Int(s.inputSegments);
  w.Key("chained_lines").Int(s.chainedLines);
  w.Key("dropped_short_lines").Int(s.droppedLines);
  w.Key("segments_before_simplify").Int(s.segmentsBeforeSimplify);
  w.Key("segments_after_simplify").Int(s.segmentsAfterSimplify);
  w.Key("simplify_max_deviation_mm").Number(s.simplifyMaxDeviationMm, 4);
  w.Key("passes").Int(s.passes);
  w.Key("ink_joins").Int(s.inkJoins);
  WriteOrder(w, "input_order", s.input);
  WriteOrder(w, "greedy_order", s.greedy);
  WriteOrder(w, "final_order", s.final);
  w.Key("optimize_s").Number(s.optimizeSeconds, 3);
  w.Key("order_converged").Bool(s.improveConverged);
  w.Key("gcode_bytes").Int(s.gcodeBytes);
  w.Key("timings_s").BeginObject();
  w.Key("place").Number(s.times.place, 4);
  w.Key("chain").Number(s.times.chain, 4);
  w.Key("simplify").Number(s.times.simplify, 4);
  w.Key("passes").Number(s.times.passes, 4);
  w.Key("ink_coverage").Number(s.times.coverage, 4);
  w.Key("greedy").Number(s.times.greedy, 4);
  w.Key("improve").Number(s.times.improve, 4);
  w.Key("emit").Number(s.times.emit, 4);
  w.Key("estimate").Number(s.times.estimate, 4);
  w.EndObject();
  w.EndObject();
}

void PrintToolpathSummary(const toolpath::ToolpathStats& s, const std::string& gcodePath) {
  if (!s.improveConverged)
    std::fprintf(stderr,
                 "penrelief: warning: the order improvement stopped at its time budget; the "
                 "order may differ between runs (raise --budget for a converged, repeatable "
                 "order)\n");
  std::string greedy;
  if (s.greedy.plotSeconds > 0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " (greedy order %.1f min)", s.greedy.plotSeconds / 60.0);
    greedy = buf;
  }
  std::printf(
      "penrelief toolpath: %lld pen lifts, %.0f mm pen-down, %.0f mm pen-up, about %.1f min%s "
      "-> %s\n",
      static_cast<long long>(s.final.totals.penLifts), s.final.totals.penDownMm,
      s.final.totals.penUpMm, s.final.plotSeconds / 60.0, greedy.c_str(), gcodePath.c_str());
}

int RunToolpath(const std::vector<std::string>& argv) {
  CommandSpec spec{"toolpath",
                   "penrelief toolpath IN.json|IN.svg --machine machines/X.toml -o out.gcode "
                   "[--svg plan.svg] [--travel] [--stats stats.json] [--budget SECONDS] "
                   "[--no-ink-joins]",
                   1,
                   {"-o", "--machine", "--svg", "--stats", "--budget", kMaxDepthOption,
                    kMaxUseCopiesOption, kMaxPointsOption, kMaxInputOption},
                   {"--travel", "--no-ink-joins"},
                   {{"--output", "-o"}}};
  spec.summary =
      "Chain, simplify, split into pen passes and order a drawing (a stroke dump or an SVG); "
      "write GRBL G-code for the machine.";
  spec.Describe("-o", "the G-code, required", "", "PATH")
      .Describe("--machine", "the machine profile", "machines/grbl_servo_a4.toml", "PATH")
      .Describe("--svg", "the plan as SVG, one layer per pen", "", "PATH")
      .Describe("--travel", "draw the pen-up moves in the plan SVG")
      .Describe("--stats", "lengths, lifts, passes and plot times (JSON)", "", "PATH")
      .Describe("--budget", "seconds for the order improvement (Or-opt, 2-opt), 0 to 3600", "1.5",
                "SECONDS")
      .Describe("--no-ink-joins", "lift the pen between every two strokes")
      .Describe(kMaxDepthOption, "deepest nesting of SVG elements or JSON arrays and objects",
                std::to_string(InputLimits{}.maxDepth), "N")
      .Describe(kMaxUseCopiesOption, "most SVG <use> copies in all",
                std::to_string(InputLimits{}.maxUseCopies), "N")
      .Describe(kMaxPointsOption, "most polyline points in the drawing",
                std::to_string(InputLimits{}.maxPoints), "N")
      .Describe(kMaxInputOption, "largest input file, MiB",
                std::to_string(InputLimits{}.maxInputBytes >> 20), "MIB");
  ParsedArgs args = ParseArgs(spec, argv);
  std::optional<std::string> out = args.Value("-o");
  if (!out) ThrowUsage("toolpath: -o out.gcode is required; usage: " + spec.usage);
  CheckOutputPaths({{*out, "the G-code"},
                    {args.Value("--svg").value_or(""), "the plan SVG"},
                    {args.Value("--stats").value_or(""), "the stats"}});
  const machine::MachineProfile machine =
      machine::LoadMachine(args.Value("--machine").value_or(machine::DefaultMachinePath()));
  toolpath::ToolpathParams params;
  if (auto b = args.Value("--budget")) {
    char* end = nullptr;
    params.optimizeSeconds = std::strtod(b->c_str(), &end);
    if (end == b->c_str() || *end ||
        !(params.optimizeSeconds >= 0 && params.optimizeSeconds <= 3600))
      ThrowUsage("toolpath: --budget " + *b + " is not a number of seconds in [0, 3600]");
  }
  params.inkJoins = !args.Flag("--no-ink-joins");
  InputLimits limits;
  auto limit = [&](const char* option, int64_t lo, int64_t hi, int64_t scale) -> int64_t {
    std::optional<std::string> v = args.Value(option);
    if (!v) return -1;
    char* end = nullptr;
    errno = 0;
    const long long n = std::strtoll(v->c_str(), &end, 10);
    if (end == v->c_str() || *end || errno == ERANGE || n < lo || n > hi)
      ThrowUsage("toolpath: " + std::string(option) + " " + Quote(*v) +
                 " is not a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                 "]");
    return n * scale;
  };
  if (int64_t n = limit(kMaxDepthOption, 1, 1000000, 1); n > 0)
    limits.maxDepth = static_cast<int>(n);
  if (int64_t n = limit(kMaxUseCopiesOption, 0, 1LL << 40, 1); n >= 0) limits.maxUseCopies = n;
  if (int64_t n = limit(kMaxPointsOption, 2, 1LL << 32, 1); n > 0) limits.maxPoints = n;
  if (int64_t n = limit(kMaxInputOption, 1, 1LL << 20, 1LL << 20); n > 0) limits.maxInputBytes = n;

  const std::string& in = args.positional[0];
  const toolpath::Drawing drawing = ReadDrawing(in, machine, limits);
  toolpath::ToolpathResult r =
      toolpath::BuildPenPlan(drawing, machine, params, args.Value("--stats").has_value());
  std::string planSvg;
  if (args.Value("--svg"))
    planSvg = toolpath::EncodePlanSvg(r.plan, machine, args.Flag("--travel"));
  std::string stats;
  if (args.Value("--stats")) {
    JsonWriter w;
    w.BeginObject();
    w.Key("input").String(in);
    w.Key("toolpath");
    WriteToolpathStats(w, r.stats, machine);
    w.EndObject();
    stats = w.str();
  }
  WriteFileAtomic(*out, r.gcode);
  if (args.Value("--svg")) WriteFileAtomic(*args.Value("--svg"), planSvg);
  if (args.Value("--stats")) WriteFileAtomic(*args.Value("--stats"), stats);
  PrintToolpathSummary(r.stats, *out);
  return 0;
}

}  // namespace penrelief::app
