#include "machine/gcode_header.h"

namespace penrelief::machine {
namespace {

constexpr const char* kHeader = "; penrelief toolpath for ";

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
