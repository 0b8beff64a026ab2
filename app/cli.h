// Command-line parsing shared by the subcommands: positional arguments and
// declared options; anything undeclared is a usage error. Every command answers
// --help with its usage, options and defaults. The specs are the one source of
// --help, the man pages (help2man reads --help), bash completion and the
// option tables in docs/commands.md (tools/check_docs.py).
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
  // What the value is: "OUT.svg" (a file of that kind; "A.svg|B.json" either),
  // "DIR", "DEVICE", "cpu|gl" (one of these words), "N"; completion follows it.
  std::string valueName;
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
  std::string brief;    // one line, lower case: `penrelief --help`, the man page's NAME
  std::string summary;  // what the command does, for --help
  std::map<std::string, OptionHelp> help;  // by option name (not alias)

  // Describes an option for --help; returns *this so calls chain.
  CommandSpec& Describe(const std::string& option, std::string text, std::string defaultValue = {},
                        std::string valueName = {}) {
    help[option] = {std::move(text), std::move(defaultValue), std::move(valueName)};
    return *this;
  }
};

// What --help says of the default machine profile (in the data folder, core/data_dir.h).
inline constexpr const char* kDefaultMachineHelp = "the bundled machines/grbl_servo_a4.toml";

// The --help text: usage, what the command does, and every option with its default.
std::string HelpText(const CommandSpec& spec);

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

// Subcommands: each has its spec and returns the process exit code.
CommandSpec MeshSpec();
CommandSpec RenderSpec();
CommandSpec DemoSpec();
CommandSpec SimulateSpec();
CommandSpec ToolpathSpec();
CommandSpec PlotSpec();
CommandSpec PortsSpec();
CommandSpec PreviewSpec();
CommandSpec SceneSpec();
CommandSpec CompletionSpec();
int RunMesh(const std::vector<std::string>& args);
int RunRender(const std::vector<std::string>& args);
int RunDemo(const std::vector<std::string>& args);
int RunSimulate(const std::vector<std::string>& args);
int RunToolpath(const std::vector<std::string>& args);
int RunPlot(const std::vector<std::string>& args);
int RunPorts(const std::vector<std::string>& args);
int RunPreview(const std::vector<std::string>& args);
int RunScene(const std::vector<std::string>& args);
int RunCompletion(const std::vector<std::string>& args);

// One subcommand: the spec behind its --help, and its body.
struct Command {
  CommandSpec (*spec)();
  int (*run)(const std::vector<std::string>& args);
};
// Every subcommand, in the order `penrelief --help` lists them (app/commands.cc).
const std::vector<Command>& Commands();
// `penrelief --help`: the commands with their briefs.
std::string UsageText();
// The bash completion script for every command, its options and their file
// kinds (`penrelief completion bash`; the package installs it).
std::string BashCompletionScript();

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
