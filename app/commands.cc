// The table of subcommands, `penrelief --help`, and `penrelief completion`:
// everything that lists the commands reads their specs from here.
#include <cstdio>
#include <sstream>

#include "app/cli.h"
#include "core/error.h"

namespace penrelief::app {

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {RenderSpec, RunRender},     {SceneSpec, RunScene},
      {ToolpathSpec, RunToolpath}, {MeshSpec, RunMesh},
      {SimulateSpec, RunSimulate}, {PlotSpec, RunPlot},
      {PreviewSpec, RunPreview},   {PortsSpec, RunPorts},
      {DemoSpec, RunDemo},         {CompletionSpec, RunCompletion},
  };
  return commands;
}

std::string UsageText() {
  std::vector<CommandSpec> specs;
  size_t width = 0;
  for (const Command& c : Commands()) {
    specs.push_back(c.spec());
    width = std::max(width, specs.back().name.size());
  }
  std::string out =
      "usage: penrelief COMMAND [ARGUMENTS] [OPTIONS]\n\n"
      "Pen-and-ink terrain drawings from real elevation data (after Mower 2010), planned and\n"
      "plotted on GRBL pen plotters or a virtual one.\n\ncommands:\n";
  for (const CommandSpec& s : specs)
    out += "  " + s.name + std::string(width - s.name.size() + 2, ' ') + s.brief + "\n";
  out +=
      "\noptions:\n"
      "  -h, --help     print this help and exit\n"
      "  -V, --version  print the version and the git commit it was built from, and exit\n"
      "\npenrelief COMMAND --help lists a command's options and defaults.\n";
  return out;
}

namespace {

// The operand a command takes, as its usage names it ("SCENE.toml|DEM"); empty: none.
std::string OperandOf(const CommandSpec& spec) {
  if (spec.positional == 0) return "";
  std::istringstream words(spec.usage);
  std::string penrelief, name, operand;
  words >> penrelief >> name >> operand;
  return operand.empty() || operand[0] == '[' || operand[0] == '-' ? "" : operand;
}

// One command's case in the completion function: its options, the kind of
// each option's value, and its operand's.
std::string CompletionCase(const CommandSpec& spec) {
  std::string opts = "-h --help", values;
  auto add = [&](const std::string& option, bool takesValue) {
    std::string names = option;
    for (const auto& [alias, target] : spec.aliases)
      if (target == option) names += "|" + alias;
    opts += " " + names;
    if (!takesValue) return;
    auto h = spec.help.find(option);
    std::string kind = h == spec.help.end() ? "" : h->second.valueName;
    values += "        " + names + ") kind='" + kind + "' ;;\n";
  };
  for (const std::string& o : spec.valueOptions) add(o, true);
  for (const std::string& o : spec.flagOptions) add(o, false);
  for (char& c : opts)
    if (c == '|') c = ' ';
  return "    " + spec.name + ")\n      opts='" + opts + "'\n      operand='" + OperandOf(spec) +
         "'\n      case $prev in\n" + values + "      esac ;;\n";
}

// The shared part: completing a value of a given kind (see OptionHelp::valueName).
constexpr const char* kCompletionValues =
    R"(# Completes $2 as a value of kind $1: FILE.ext files of that kind (A.x|B.y:
# either), DIR folders, DEVICE serial devices, DEM or STEM any file, lower-case
# words themselves; other kinds (N, CRS, ...) are typed, not completed.
_penrelief_value() {
  local kind=$1 cur=$2 alt words=() IFS=$'\n'
  local -a reply=()
  for alt in ${kind//|/$'\n'}; do
    case $alt in
      *.*) reply+=($(compgen -f -X "!*.${alt##*.}" -- "$cur") $(compgen -d -- "$cur")) ;;
      DIR) reply+=($(compgen -d -- "$cur")) ;;
      DEVICE) reply+=($(compgen -f -- "${cur:-/dev/tty}")) ;;
      DEM|STEM) reply+=($(compgen -f -- "$cur")) ;;
      *[A-Z]*) ;;
      *) words+=("$alt") ;;
    esac
  done
  [ ${#words[@]} -gt 0 ] && reply+=($(compgen -W "${words[*]}" -- "$cur"))
  [ ${#reply[@]} -gt 0 ] && [ ${#words[@]} -eq 0 ] && compopt -o filenames 2>/dev/null
  COMPREPLY=($(printf '%s\n' "${reply[@]}" | LC_ALL=C sort -u))
}

)";

}  // namespace

std::string BashCompletionScript() {
  std::string commands;
  std::string cases;
  for (const Command& c : Commands()) {
    CommandSpec spec = c.spec();
    commands += (commands.empty() ? "" : " ") + spec.name;
    cases += CompletionCase(spec);
  }
  return "# bash completion for penrelief: its commands, their options and the files each\n"
         "# takes. Written by `penrelief completion bash` from the commands' definitions.\n" +
         std::string(kCompletionValues) +
         "_penrelief() {\n"
         "  local cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD-1]}\n"
         "  local opts='' operand='' kind='-'\n"
         "  COMPREPLY=()\n"
         "  # --option=value: bash splits at the '='.\n"
         "  if [ \"$cur\" = = ]; then cur=''; elif [ \"$prev\" = = ] && [ $COMP_CWORD -gt 2 ]; "
         "then\n"
         "    prev=${COMP_WORDS[COMP_CWORD-2]}\n  fi\n"
         "  if [ $COMP_CWORD -le 1 ]; then\n"
         "    COMPREPLY=($(compgen -W '" +
         commands +
         " -h --help -V --version' -- \"$cur\"))\n"
         "    return 0\n  fi\n"
         "  case ${COMP_WORDS[1]} in\n" +
         cases +
         "    *) return 0 ;;\n  esac\n"
         "  if [ \"$kind\" != - ]; then _penrelief_value \"$kind\" \"$cur\"; return 0; fi\n"
         "  if [[ $cur == -* ]] || [ -z \"$operand\" ]; then\n"
         "    COMPREPLY=($(compgen -W \"$opts\" -- \"$cur\"))\n"
         "  else\n"
         "    _penrelief_value \"$operand\" \"$cur\"\n  fi\n"
         "}\n"
         "complete -F _penrelief penrelief\n";
}

CommandSpec CompletionSpec() {
  CommandSpec spec{"completion", "penrelief completion bash", 1, {}, {}, {}};
  spec.brief = "print the bash completion script";
  spec.summary =
      "Print the bash completion script for penrelief's commands, options and the files "
      "they take (the package installs it; else: source <(penrelief completion bash)).";
  return spec;
}

int RunCompletion(const std::vector<std::string>& args) {
  const CommandSpec spec = CompletionSpec();
  ParsedArgs parsed = ParseArgs(spec, args);
  if (parsed.positional[0] != "bash")
    ThrowUsage("completion: only bash is known, not '" + parsed.positional[0] +
               "'; usage: " + spec.usage);
  std::fputs(BashCompletionScript().c_str(), stdout);
  return 0;
}

}  // namespace penrelief::app
