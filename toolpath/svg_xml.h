// The XML under an SVG as the toolpath's SVG reader sees it: a flat list of
// elements with their line numbers (pugixml parses without recursion;
// character references and the DOCTYPE's internal entities are decoded, with
// their expansion bounded), the input limits, and the one way a reader reports
// an error at a line of its file.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/limits.h"

namespace penrelief::toolpath::svg {

inline bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f';
}
inline bool IsDigit(char c) {
  return c >= '0' && c <= '9';
}
inline bool IsAlpha(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}

inline std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsSpace(s.back())) s.remove_suffix(1);
  return s;
}

struct XmlAttr {
  std::string name, value;
  int line = 0;  // where the value starts
};

struct XmlNode {
  std::string name;
  std::vector<XmlAttr> attrs;
  std::vector<uint32_t> children;
  int line = 0;

  const XmlAttr* Find(std::string_view n) const {
    for (const XmlAttr& a : attrs)
      if (a.name == n) return &a;
    return nullptr;
  }
};

// The file being read, for messages: "NAME:LINE: what".
class Source {
 public:
  explicit Source(const std::string& name) : name_(name) {}
  const std::string& name() const { return name_; }
  [[noreturn]] void Fail(int line, const std::string& what) const;
  // A refusal for one of the input limits (LimitExceeded).
  [[noreturn]] void FailLimit(Limit which, int line, const std::string& what) const;
  // An error inside an attribute value, at the line of `offset` in it.
  [[noreturn]] void FailIn(const XmlNode& node, const XmlAttr& a, size_t offset,
                           const std::string& what) const;

 private:
  const std::string& name_;
};

// All elements of the document in document order (the root is [0]); errors
// name `name` and the line. Nesting deeper than limits.maxDepth and entity
// expansion past limits.maxEntityBytes are refused.
std::vector<XmlNode> ReadXml(std::string_view text, const std::string& name,
                             const InputLimits& limits);

}  // namespace penrelief::toolpath::svg
