#include "core/config.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "core/error.h"
#include "core/format.h"
#include "core/safe_text.h"

namespace penrelief {

bool Range::Contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (loOpen ? !(v > lo) : !(v >= lo)) return false;
  if (hiOpen ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

namespace {

// An integer or float node as a double; nullopt for anything else.
std::optional<double> NumericValue(const toml::node& node) {
  if (auto i = node.value_exact<int64_t>()) return static_cast<double>(*i);
  if (auto f = node.value_exact<double>()) return *f;
  return std::nullopt;
}

size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

const char* TypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}

}  // namespace

std::string Range::Describe() const {
  bool hasLo = lo > -1e299, hasHi = hi < 1e299;
  if (hasLo && hasHi)
    return std::string("in ") + (loOpen ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) +
           (hiOpen ? ")" : "]");
  if (hasLo) return std::string(loOpen ? "> " : ">= ") + FormatNumber(lo);
  if (hasHi) return std::string(hiOpen ? "< " : "<= ") + FormatNumber(hi);
  return "finite";
}

struct ConfigFile::Impl {
  std::vector<toml::table> layers;  // the file first, then what it extends, in order

  // The node at a dotted key in the first layer that has it (nodes keep their
  // file and line, since layers are never merged into copies).
  toml::node_view<const toml::node> Find(std::string_view key) const {
    if (dropped.count(key)) return {};
    for (const toml::table& t : layers)
      if (auto node = t.at_path(key)) return node;
    return {};
  }
  std::set<std::string, std::less<>> asked, dropped;
  std::set<std::string, std::less<>> declared;  // empty: any key may be asked for
};

ConfigFile::ConfigFile() : impl_(std::make_unique<Impl>()) {}
ConfigFile::ConfigFile(ConfigFile&&) noexcept = default;
ConfigFile& ConfigFile::operator=(ConfigFile&&) noexcept = default;
ConfigFile::~ConfigFile() = default;

namespace {

std::string ReadConfigText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) ThrowUsage(path + ": no such file");
    ThrowUsage(path + ": cannot read the file");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

toml::table ParseTable(std::string_view text, const std::string& name) {
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    ThrowUsage(name + ":" + std::to_string(e.source().begin.line) +
               ": not valid TOML: " + std::string(e.description()));
  }
}

// The file's table followed by those of the files it extends.
void LoadWithBases(const std::string& path, int depth, std::vector<toml::table>& layers) {
  toml::table table = ParseTable(ReadConfigText(path), path);
  auto ext = table["extends"];
  std::optional<std::string> base;
  int line = 0;
  if (ext) {
    base = ext.value_exact<std::string>();
    line = static_cast<int>(ext.node()->source().begin.line);
    if (!base) ThrowUsage(path + ":" + std::to_string(line) + ": extends must be a file name");
    if (depth >= 8)
      ThrowUsage(path + ":" + std::to_string(line) + ": extends nests too deep (a cycle?)");
    table.erase("extends");
  }
  layers.push_back(std::move(table));
  if (!base) return;
  std::filesystem::path p(*base);
  if (p.is_relative()) p = std::filesystem::path(path).parent_path() / p;
  const std::string basePath = p.lexically_normal().string();
  std::error_code ec;
  if (!std::filesystem::exists(basePath, ec))
    ThrowUsage(path + ":" + std::to_string(line) + ": extends " + Quote(*base) +
               ", which does not exist (looked for " + basePath + ")");
  LoadWithBases(basePath, depth + 1, layers);
}

}  // namespace

ConfigFile ConfigFile::Load(const std::string& path) {
  ConfigFile cfg;
  cfg.path_ = path;
  LoadWithBases(path, 0, cfg.impl_->layers);
  return cfg;
}

ConfigFile ConfigFile::Parse(std::string_view text, const std::string& name) {
  ConfigFile cfg;
  cfg.path_ = name;
  cfg.impl_->layers.push_back(ParseTable(text, name));
  return cfg;
}

void ConfigFile::Declare(const std::vector<std::string>& keys) {
  impl_->declared.insert(keys.begin(), keys.end());
}

void ConfigFile::Ask(std::string_view key) {
  if (!impl_->declared.empty() && !impl_->declared.count(key))
    throw std::logic_error("config key " + std::string(key) + " is read but not declared");
  impl_->asked.emplace(key);
}

bool ConfigFile::Has(std::string_view key) const {
  return static_cast<bool>(impl_->Find(key));
}

int ConfigFile::Layer(std::string_view key) const {
  if (impl_->dropped.count(key)) return -1;
  for (size_t i = 0; i < impl_->layers.size(); ++i)
    if (impl_->layers[i].at_path(key)) return static_cast<int>(i);
  return -1;
}

void ConfigFile::Drop(std::string_view key) {
  Ask(key);
  impl_->dropped.emplace(key);
}

std::string ConfigFile::Where(std::string_view key) const {
  auto node = impl_->Find(key);
  if (!node) return path_;
  const toml::source_region& src = node.node()->source();
  std::string file = src.path ? *src.path : path_;
  return file + ":" + std::to_string(src.begin.line);
}

void ConfigFile::Fail(std::string_view key, const std::string& message) const {
  ThrowUsage(Where(key) + ": " + std::string(key) + " " + message);
}

std::optional<double> ConfigFile::Number(std::string_view key, Range range) {
  Ask(key);
  auto node = impl_->Find(key);
  if (!node) return std::nullopt;
  std::optional<double> n = NumericValue(*node.node());
  if (!n) Fail(key, std::string("must be a number, not ") + TypeName(*node.node()));
  double v = *n;
  if (!range.Contains(v))
    Fail(key, "= " + FormatNumber(v) + " is out of range: must be " + range.Describe());
  return v;
}

double ConfigFile::Number(std::string_view key, double fallback, Range range) {
  return Number(key, range).value_or(fallback);
}

double ConfigFile::RequiredNumber(std::string_view key, Range range) {
  std::optional<double> v = Number(key, range);
  if (!v) ThrowUsage(path_ + ": missing required key " + std::string(key));
  return *v;
}

std::optional<long long> ConfigFile::Integer(std::string_view key, Range range) {
  Ask(key);
  auto node = impl_->Find(key);
  if (!node) return std::nullopt;
  auto i = node.value_exact<int64_t>();
  if (!i) Fail(key, std::string("must be an integer, not ") + TypeName(*node.node()));
  if (!range.Contains(static_cast<double>(*i)))
    Fail(key, "= " + std::to_string(*i) + " is out of range: must be " + range.Describe());
  return *i;
}

long long ConfigFile::Integer(std::string_view key, long long fallback, Range range) {
  return Integer(key, range).value_or(fallback);
}

std::optional<std::string> ConfigFile::String(std::string_view key) {
  Ask(key);
  auto node = impl_->Find(key);
  if (!node) return std::nullopt;
  auto s = node.value_exact<std::string>();
  if (!s) Fail(key, std::string("must be a string, not ") + TypeName(*node.node()));
  return *s;
}

std::string ConfigFile::String(std::string_view key, const std::string& fallback) {
  return String(key).value_or(fallback);
}

std::string ConfigFile::RequiredString(std::string_view key) {
  std::optional<std::string> s = String(key);
  if (!s) ThrowUsage(path_ + ": missing required key " + std::string(key));
  return *s;
}

std::optional<std::string> ConfigFile::Path(std::string_view key) {
  std::optional<std::string> s = String(key);
  if (!s) return std::nullopt;
  std::filesystem::path p(*s);
  if (p.is_absolute()) return *s;
  const toml::source_region& src = impl_->Find(key).node()->source();
  std::string file = src.path ? *src.path : path_;
  return (std::filesystem::path(file).parent_path() / p).lexically_normal().string();
}

bool ConfigFile::Bool(std::string_view key, bool fallback) {
  Ask(key);
  auto node = impl_->Find(key);
  if (!node) return fallback;
  auto b = node.value_exact<bool>();
  if (!b) Fail(key, std::string("must be true or false, not ") + TypeName(*node.node()));
  return *b;
}

std::string ConfigFile::Choice(std::string_view key, const std::string& fallback,
                               const std::vector<std::string>& choices) {
  std::optional<std::string> s = String(key);
  if (!s) return fallback;
  if (std::find(choices.begin(), choices.end(), *s) == choices.end()) {
    std::string list;
    for (const std::string& c : choices) list += (list.empty() ? "\"" : ", \"") + c + "\"";
    Fail(key, "= \"" + *s + "\" is not one of " + list);
  }
  return *s;
}

std::optional<std::vector<double>> ConfigFile::NumberArray(std::string_view key, size_t count,
                                                           Range range) {
  Ask(key);
  auto node = impl_->Find(key);
  if (!node) return std::nullopt;
  const toml::array* arr = node.as_array();
  if (!arr) Fail(key, std::string("must be an array of numbers, not ") + TypeName(*node.node()));
  if (count != 0 && arr->size() != count)
    Fail(key,
         "must hold " + std::to_string(count) + " numbers, not " + std::to_string(arr->size()));
  std::vector<double> out;
  for (const toml::node& el : *arr) {
    std::optional<double> n = NumericValue(el);
    if (!n) Fail(key, std::string("must hold numbers only, not ") + TypeName(el));
    double v = *n;
    if (!range.Contains(v))
      Fail(key, "holds " + FormatNumber(v) + ", out of range: each must be " + range.Describe());
    out.push_back(v);
  }
  return out;
}

void ConfigFile::RejectUnknownKeys() const {
  // Walk leaves in load order and file order, so the first unknown key
  // reported is the first one a reader of the files meets.
  struct Leaf {
    std::string key;
    std::string file;
    int line;
  };
  std::vector<Leaf> unknown;
  auto where = [&](const toml::node& node) {
    const toml::source_region& src = node.source();
    return std::pair{src.path ? *src.path : path_, static_cast<int>(src.begin.line)};
  };
  auto walk = [&](auto&& self, const toml::table& table, const std::string& prefix) -> void {
    for (const auto& [k, node] : table) {
      if (k.str().find('.') != std::string_view::npos) {
        auto [file, line] = where(node);
        ThrowUsage(file + ":" + std::to_string(line) + ": key \"" + std::string(k.str()) +
                   "\" has a dot inside its quotes; write it as a dotted key or a table");
      }
      std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      if (const toml::table* sub = node.as_table()) {
        self(self, *sub, key);
      } else if (!impl_->asked.count(key)) {
        auto [file, line] = where(node);
        unknown.push_back({key, file, line});
      }
    }
  };
  for (const toml::table& layer : impl_->layers) {
    size_t before = unknown.size();
    walk(walk, layer, "");
    std::stable_sort(unknown.begin() + static_cast<long>(before), unknown.end(),
                     [](const Leaf& a, const Leaf& b) { return a.line < b.line; });
  }
  if (unknown.empty()) return;
  const Leaf& first = unknown.front();
  std::string best;
  size_t bestDist = 4;
  for (const std::string& known : impl_->asked) {
    size_t d = EditDistance(first.key, known);
    if (d < bestDist) {
      bestDist = d;
      best = known;
    }
  }
  std::string msg =
      first.file + ":" + std::to_string(first.line) + ": unknown key '" + first.key + "'";
  if (!best.empty()) msg += " (did you mean '" + best + "'?)";
  ThrowUsage(msg);
}

}  // namespace penrelief
