#include "machine/gcode_header.h"

#include <cstdlib>

#include "core/format.h"

namespace penrelief::machine {
namespace {

constexpr const char* kHeader = "; penrelief toolpath for ";
constexpr std::string_view kPen = "; penrelief pen ";

// A decimal at the front of `s`, which it consumes; nothing when none is there.
std::optional<double> TakeNumber(std::string_view& s) {
  std::string text(s.substr(0, std::min<size_t>(s.size(), 32)));
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str()) return std::nullopt;
  s.remove_prefix(static_cast<size_t>(end - text.c_str()));
  return v;
}

bool Take(std::string_view& s, std::string_view word) {
  if (s.substr(0, word.size()) != word) return false;
  s.remove_prefix(word.size());
  return true;
}

}  // namespace

std::string CommentSafe(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool ok =
        c >= 0x20 && c < 0x7f && c != '?' && c != '!' && c != '~' && c != '(' && c != ')';
    out += ok ? c : '_';
  }
  return out;
}

std::string HeaderLine(const MachineProfile& m) {
  return kHeader + CommentSafe(m.name) + "\n";
}

std::string JobProfileName(const std::string& text) {
  const std::string header = kHeader;
  if (text.rfind(header, 0) != 0) return {};
  size_t end = text.find_first_of("\r\n");
  if (end == std::string::npos) end = text.size();
  return text.substr(header.size(), end - header.size());
}

bool MadeFor(const std::string& made, const MachineProfile& m) {
  return made == CommentSafe(m.name);
}

}  // namespace penrelief::machine

namespace penrelief::machine {

std::string PenLine(const Pen& pen, size_t index, size_t count) {
  return std::string(kPen) + std::to_string(index + 1) + "/" + std::to_string(count) + " '" +
         CommentSafe(pen.name) + "' " + FormatNumber(pen.widthMm) + " mm " + HexColor(pen.color) +
         "\n";
}

std::string LayerLabel(const Pen& pen, size_t order) {
  return std::to_string(order + 1) + " " + pen.name;
}

std::optional<JobPen> ParsePenLine(std::string_view s) {
  if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
  if (!Take(s, kPen)) return std::nullopt;
  JobPen p;
  std::optional<double> index = TakeNumber(s);
  if (!index || !Take(s, "/")) return std::nullopt;
  std::optional<double> count = TakeNumber(s);
  if (!count || !Take(s, " '")) return std::nullopt;
  const size_t quote = s.find('\'');
  if (quote == std::string_view::npos || quote == 0) return std::nullopt;
  p.pen.name = std::string(s.substr(0, quote));
  s.remove_prefix(quote + 1);
  if (!Take(s, " ")) return std::nullopt;
  std::optional<double> width = TakeNumber(s);
  if (!width || !(*width > 0) || !Take(s, " mm ")) return std::nullopt;
  std::optional<Rgb> color = ParseCssColor(s);
  if (!color) return std::nullopt;
  p.index = static_cast<int>(*index) - 1;
  p.count = static_cast<int>(*count);
  if (p.index < 0 || p.index >= p.count || *index != p.index + 1 || *count != p.count)
    return std::nullopt;
  p.pen.widthMm = *width;
  p.pen.color = *color;
  return p;
}

}  // namespace penrelief::machine
