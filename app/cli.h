// Command-line parsing shared by the subcommands: positional arguments and
// declared options; anything undeclared is a usage error.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace penrelief {

struct CommandSpec {
  std::string name;
  std::string usage;                           // one line, shown with usage errors
  size_t positional = 0;                       // exact number of positional arguments
  std::set<std::string> valueOptions;          // e.g. "-o", "--png"
  std::set<std::string> flagOptions;           // e.g. "--update"
  std::map<std::string, std::string> aliases;  // e.g. "--output" -> "-o"
};

struct ParsedArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;
  std::set<std::string> flags;
  std::optional<std::string> Value(const std::string& key) const;
  bool Flag(const std::string& key) const { return flags.count(key) > 0; }
};

// Parses argv after the subcommand name; throws a usage Error quoting spec.usage.
ParsedArgs ParseArgs(const CommandSpec& spec, const std::vector<std::string>& args);

// Subcommands: each returns the process exit code.
int RunMesh(const std::vector<std::string>& args);
int RunRender(const std::vector<std::string>& args);
int RunDemo(const std::vector<std::string>& args);
int RunSimulate(const std::vector<std::string>& args);
int RunToolpath(const std::vector<std::string>& args);
int RunPlot(const std::vector<std::string>& args);
int RunPorts(const std::vector<std::string>& args);
int RunPreview(const std::vector<std::string>& args);
int RunScene(const std::vector<std::string>& args);

// Where `render` writes; everything but the SVG is optional.
struct RenderOutputs {
  std::string svg;
  std::optional<std::string> png;
  std::optional<std::string> strokes;
  std::optional<std::string> stats;
  std::optional<std::string> gcode;    // the toolpath for `machine`
  std::optional<std::string> machine;  // a machine profile (default: DefaultMachinePath())
  std::optional<std::string> planSvg;  // the toolpath as SVG
  std::string backend = "cpu";         // "cpu" or "gl" (the mask and the PNG on the GPU)
  std::optional<std::string> tone;     // the target tone (W / MW per pixel) as PNG
  bool drawForMachine = false;         // --machine given: page and pen are the machine's
};
// Renders a scene file to its outputs (used by render and demo); a DEM path
// instead of a scene draws its starter scene (render/starter_scene.h), with
// `demCrs` as its dem.crs.
int RenderScene(const std::string& scenePath, const RenderOutputs& outputs,
                const std::optional<std::string>& demCrs = std::nullopt);

}  // namespace penrelief
