// Command-line parsing shared by the subcommands: positional arguments and
// declared options; anything undeclared is a usage error. Every command answers
// --help with its usage, options and defaults.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace penrelief::app {

// What --help says about one option: a sentence, and its default when it has one.
struct OptionHelp {
  std::string text;
  std::string defaultValue;  // empty: no default shown
  std::string valueName;     // e.g. "PATH", "N"; empty: "VALUE"
};

struct CommandSpec {
  CommandSpec(std::string name_, std::string usage_, size_t positional_,
              std::set<std::string> valueOptions_ = {}, std::set<std::string> flagOptions_ = {},
              std::map<std::string, std::string> aliases_ = {})
      : name(std::move(name_)),
        usage(std::move(usage_)),
        positional(positional_),
        valueOptions(std::move(valueOptions_)),
        flagOptions(std::move(flagOptions_)),
        aliases(std::move(aliases_)) {}

  std::string name;
  std::string usage;                           // one line, shown with usage errors
  size_t positional = 0;                       // exact number of positional arguments
  std::set<std::string> valueOptions;          // e.g. "-o", "--png"
  std::set<std::string> flagOptions;           // e.g. "--update"
  std::map<std::string, std::string> aliases;  // e.g. "--output" -> "-o"
  std::set<std::string> standalone;            // flags that are the whole command (scene --keys)
  std::string summary;                         // what the command does, for --help
  std::map<std::string, OptionHelp> help;      // by option name (not alias)

  // Describes an option for --help; returns *this so calls chain.
  CommandSpec& Describe(const std::string& option, std::string text, std::string defaultValue = {},
                        std::string valueName = {}) {
    help[option] = {std::move(text), std::move(defaultValue), std::move(valueName)};
    return *this;
  }
};

// Thrown by ParseArgs for --help (or -h): main prints `text` on stdout and exits 0.
struct HelpRequested {
  std::string text;
};

struct ParsedArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;
  std::set<std::string> flags;
  std::optional<std::string> Value(const std::string& key) const;
  bool Flag(const std::string& key) const { return flags.count(key) > 0; }
};

// Parses argv after the subcommand name (with CLI11); throws a usage Error quoting
// spec.usage, or HelpRequested for --help.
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
// instead of a scene draws its starter scene (render/scene/starter_scene.h), with
// `demCrs` as its dem.crs.
int RenderScene(const std::string& scenePath, const RenderOutputs& outputs,
                const std::optional<std::string>& demCrs = std::nullopt);

}  // namespace penrelief::app
