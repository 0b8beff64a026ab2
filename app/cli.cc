#include "app/cli.h"

#include "core/error.h"

namespace penrelief {

std::optional<std::string> ParsedArgs::Value(const std::string& key) const {
  auto it = values.find(key);
  if (it == values.end()) return std::nullopt;
  return it->second;
}

ParsedArgs ParseArgs(const CommandSpec& spec, const std::vector<std::string>& args) {
  ParsedArgs out;
  auto fail = [&](const std::string& why) {
    ThrowUsage(spec.name + ": " + why + "; usage: " + spec.usage);
  };
  for (size_t i = 0; i < args.size(); ++i) {
    std::string a = args[i];
    std::string inlineValue;
    bool hasInline = false;
    if (a.rfind("--", 0) == 0 && a.find('=') != std::string::npos) {
      inlineValue = a.substr(a.find('=') + 1);
      a = a.substr(0, a.find('='));
      hasInline = true;
    }
    if (auto al = spec.aliases.find(a); al != spec.aliases.end()) a = al->second;
    if (a.size() > 1 && a[0] == '-') {
      if (spec.valueOptions.count(a)) {
        if (hasInline) {
          out.values[a] = inlineValue;
        } else {
          if (i + 1 >= args.size()) fail("option " + a + " needs a value");
          out.values[a] = args[++i];
        }
      } else if (spec.flagOptions.count(a) && !hasInline) {
        out.flags.insert(a);
      } else {
        fail("unknown option '" + args[i] + "'");
      }
    } else {
      out.positional.push_back(a);
    }
  }
  if (out.positional.size() != spec.positional)
    fail(out.positional.size() < spec.positional ? "missing argument" : "too many arguments");
  return out;
}

}  // namespace penrelief
