// Scene and machine files are TOML, read once into validated structs. Every
// accessor range-checks its key and marks it read; RejectUnknownKeys() then
// fails on any key nobody asked for, naming the file and line (a typo is an error).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace penrelief {

// An interval for a numeric key; open ends exclude the bound.
struct Range {
  double lo = -1e300;
  double hi = 1e300;
  bool loOpen = false;
  bool hiOpen = false;

  static Range Closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range Open(double lo, double hi) { return {lo, hi, true, true}; }
  static Range Above(double lo) { return {lo, 1e300, true, false}; }
  static Range AtLeast(double lo) { return {lo, 1e300, false, false}; }
  static Range Any() { return {}; }
  bool Contains(double v) const;
  std::string Describe() const;
};

class ConfigFile {
 public:
  // Parses a TOML file; a missing file or a syntax error is a usage Error naming it.
  // A top-level `extends = "base.toml"` (relative to the file) loads that file
  // first and lays this one over it, key by key.
  static ConfigFile Load(const std::string& path);
  // Parses TOML text; `name` stands for the file in messages.
  static ConfigFile Parse(std::string_view text, const std::string& name);

  ConfigFile(ConfigFile&&) noexcept;
  ConfigFile& operator=(ConfigFile&&) noexcept;
  ~ConfigFile();

  const std::string& path() const { return path_; }

  bool Has(std::string_view key) const;
  // How far from this file the key is set: 0 here, 1 in the file it extends,
  // and so on; -1 when it is absent.
  int Layer(std::string_view key) const;
  // From now on the key reads as absent and counts as known (for a base's key
  // that a nearer file's way of setting the same thing replaces).
  void Drop(std::string_view key);
  // A number (integer or float) at a dotted key, checked against `range`.
  std::optional<double> Number(std::string_view key, Range range = Range::Any());
  double Number(std::string_view key, double fallback, Range range);
  double RequiredNumber(std::string_view key, Range range);
  std::optional<long long> Integer(std::string_view key, Range range = Range::Any());
  long long Integer(std::string_view key, long long fallback, Range range);
  std::optional<std::string> String(std::string_view key);
  std::string String(std::string_view key, const std::string& fallback);
  std::string RequiredString(std::string_view key);
  // A string naming a file, resolved against the folder of the file that set it.
  std::optional<std::string> Path(std::string_view key);
  bool Bool(std::string_view key, bool fallback);
  // One of `choices`; anything else is an error listing them.
  std::string Choice(std::string_view key, const std::string& fallback,
                     const std::vector<std::string>& choices);
  // An array of exactly `count` numbers (count 0: any length).
  std::optional<std::vector<double>> NumberArray(std::string_view key, size_t count,
                                                 Range range = Range::Any());

  // From now on only these keys may be read: reading another is a programming
  // error (std::logic_error), so every key a file can have is in one registry.
  void Declare(const std::vector<std::string>& keys);

  // Throws a usage Error for the first key present in the file that no accessor read.
  void RejectUnknownKeys() const;

  // "file:line" of a key, or just "file" when the key is absent.
  std::string Where(std::string_view key) const;
  // Throws a usage Error "file:line: KEY MESSAGE".
  [[noreturn]] void Fail(std::string_view key, const std::string& message) const;

 private:
  ConfigFile();
  void Ask(std::string_view key);  // checks Declare's list and marks the key read
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

}  // namespace penrelief
