#include "app/cli.h"

#include <CLI/CLI.hpp>
#include <algorithm>

#include "core/error.h"

namespace penrelief::app {

std::optional<std::string> ParsedArgs::Value(const std::string& key) const {
  auto it = values.find(key);
  if (it == values.end()) return std::nullopt;
  return it->second;
}

namespace {

// The names CLI11 accepts for an option and its aliases: "-o,--output".
std::string NamesOf(const CommandSpec& spec, const std::string& option) {
  std::string names = option;
  for (const auto& [alias, target] : spec.aliases)
    if (target == option) names += "," + alias;
  return names;
}

// The --help text: usage, what the command does, and every option with its default.
std::string HelpText(const CommandSpec& spec) {
  std::vector<std::pair<std::string, std::string>> rows;
  auto add = [&](const std::string& option, bool takesValue) {
    std::string left = option;
    for (const auto& [alias, target] : spec.aliases)
      if (target == option) left += ", " + alias;
    auto h = spec.help.find(option);
    if (takesValue)
      left += " " + (h != spec.help.end() && !h->second.valueName.empty() ? h->second.valueName
                                                                          : std::string("VALUE"));
    std::string right;
    if (h != spec.help.end()) {
      right = h->second.text;
      if (!h->second.defaultValue.empty()) right += " [default: " + h->second.defaultValue + "]";
    }
    rows.emplace_back(left, right);
  };
  for (const std::string& o : spec.valueOptions) add(o, true);
  for (const std::string& o : spec.flagOptions) add(o, false);
  rows.emplace_back("-h, --help", "print this help and exit");
  size_t width = 0;
  for (const auto& r : rows) width = std::max(width, r.first.size());
  std::string out = "usage: " + spec.usage + "\n";
  if (!spec.summary.empty()) out += "\n" + spec.summary + "\n";
  out += "\noptions:\n";
  for (const auto& [left, right] : rows) {
    out += "  " + left;
    if (!right.empty()) out += std::string(width - left.size() + 2, ' ') + right;
    out += "\n";
  }
  return out;
}

}  // namespace

ParsedArgs ParseArgs(const CommandSpec& spec, const std::vector<std::string>& args) {
  auto fail = [&](const std::string& why) {
    ThrowUsage(spec.name + ": " + why + "; usage: " + spec.usage);
  };
  CLI::App app(spec.summary, "penrelief " + spec.name);
  app.set_help_flag();  // --help is answered below, with our own text
  app.allow_extras(true);
  app.positionals_at_end(false);
  CLI::Option* help = app.add_flag("-h,--help");
  std::vector<std::string> positional;
  app.add_option("args", positional)->group("");
  std::vector<std::pair<std::string, CLI::Option*>> values, flags;
  for (const std::string& o : spec.valueOptions)
    values.emplace_back(o, app.add_option(NamesOf(spec, o))
                               ->type_size(1)
                               ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast));
  for (const std::string& o : spec.flagOptions)
    flags.emplace_back(
        o, app.add_flag(NamesOf(spec, o))->multi_option_policy(CLI::MultiOptionPolicy::TakeLast));
  if (!args.empty()) {
    std::string last = args.back();
    if (auto al = spec.aliases.find(last); al != spec.aliases.end()) last = al->second;
    if (spec.valueOptions.count(last)) fail("option " + last + " needs a value");
  }
  // CLI11 wants argv back to front.
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    fail(std::string(e.what()));
  }
  if (help->count() > 0) throw HelpRequested{HelpText(spec)};
  for (const std::string& extra : app.remaining())
    if (extra.size() > 1 && extra[0] == '-') fail("unknown option '" + extra + "'");
  ParsedArgs out;
  out.positional = positional;
  for (const std::string& extra : app.remaining()) out.positional.push_back(extra);
  for (const auto& [name, opt] : values)
    if (opt->count() > 0) {
      if (opt->results().empty()) fail("option " + name + " needs a value");
      out.values[name] = opt->results().back();
    }
  for (const auto& [name, opt] : flags)
    if (opt->count() > 0) out.flags.insert(name);
  bool alone = out.positional.empty() && out.flags.size() == 1 && out.values.empty() &&
               spec.standalone.count(*out.flags.begin());
  if (out.positional.size() != spec.positional && !alone)
    fail(out.positional.size() < spec.positional ? "missing argument" : "too many arguments");
  return out;
}

}  // namespace penrelief::app
