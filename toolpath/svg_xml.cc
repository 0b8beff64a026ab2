#include "toolpath/svg_xml.h"

#include <algorithm>
#include <charconv>
#include <unordered_map>

#include <pugixml.hpp>

#include "core/error.h"
#include "core/safe_text.h"

namespace penrelief::toolpath::svg {
namespace {

void AppendUtf8(std::string& out, uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

// The XML under the SVG: pugixml parses (without recursion, no entity
// expansion of its own); this turns its tree into a flat element list with line
// numbers, decoding character references and the DOCTYPE's internal entities
// (as Illustrator writes them), with the total expansion bounded.
class XmlReader {
 public:
  XmlReader(std::string_view text, const std::string& name, const InputLimits& limits)
      : text_(text), src_(name), limits_(limits) {
    for (size_t i = 0; i < text_.size(); ++i)
      if (text_[i] == '\n') newlines_.push_back(i);
  }

  // All elements in document order; the root is nodes[0].
  std::vector<XmlNode> Parse() {
    buffer_.assign(text_.begin(), text_.end());
    pugi::xml_document doc;
    const unsigned options = pugi::parse_minimal | pugi::parse_doctype | pugi::parse_fragment;
    pugi::xml_parse_result result =
        doc.load_buffer_inplace(buffer_.data(), buffer_.size(), options, pugi::encoding_utf8);
    if (!result) {
      const size_t at =
          std::min(text_.size(), static_cast<size_t>(std::max<ptrdiff_t>(0, result.offset)));
      Fail(LineAt(at), XmlError(result, at));
    }
    std::vector<XmlNode> nodes;
    size_t first = text_.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
    while (first < text_.size() && IsSpace(text_[first])) ++first;
    if (first < text_.size() && text_[first] != '<')
      Fail(LineAt(first), "text outside the root element");
    for (pugi::xml_node top = doc.first_child(); top; top = top.next_sibling()) {
      if (top.type() == pugi::node_pcdata)
        Fail(LineOfPointer(top.value(), 1), "text outside the root element");
      if (top.type() == pugi::node_doctype) ReadDoctype(top);
      if (top.type() != pugi::node_element) continue;
      if (!nodes.empty())
        Fail(LineOf(top), "a second root element <" + std::string(top.name()) + ">");
      // Depth first, children in order, with an explicit stack.
      struct Item {
        pugi::xml_node node;
        uint32_t parent;
        int depth;
      };
      std::vector<Item> stack{{top, UINT32_MAX, 1}};
      while (!stack.empty()) {
        Item it = stack.back();
        stack.pop_back();
        if (it.depth > limits_.maxDepth)
          src_.FailLimit(
              Limit::Depth, LineOf(it.node),
              "elements nest deeper than the limit of " + std::to_string(limits_.maxDepth));
        const uint32_t idx = static_cast<uint32_t>(nodes.size());
        nodes.push_back(Convert(it.node));
        if (it.parent != UINT32_MAX) nodes[it.parent].children.push_back(idx);
        const size_t mark = stack.size();
        for (pugi::xml_node c = it.node.first_child(); c; c = c.next_sibling())
          if (c.type() == pugi::node_element) stack.push_back({c, idx, it.depth + 1});
        std::reverse(stack.begin() + static_cast<ptrdiff_t>(mark), stack.end());
      }
    }
    if (nodes.empty()) Fail(1, "no root element: not an SVG file");
    return nodes;
  }

 private:
  [[noreturn]] void Fail(int line, const std::string& what) const { src_.Fail(line, what); }
  int LineAt(size_t offset) const {
    return 1 + static_cast<int>(std::lower_bound(newlines_.begin(), newlines_.end(), offset) -
                                newlines_.begin());
  }
  // The line of a pointer into the parse buffer; `fallback` when it is not in it.
  int LineOfPointer(const char* p, int fallback) const {
    if (p < buffer_.data() || p >= buffer_.data() + buffer_.size()) return fallback;
    return LineAt(static_cast<size_t>(p - buffer_.data()));
  }
  int LineOf(const pugi::xml_node& n) const {
    return LineAt(static_cast<size_t>(std::max<ptrdiff_t>(0, n.offset_debug())));
  }

  // The end tag at or just before `at`, e.g. "</g>"; empty when there is none.
  std::string EndTagNear(size_t at) const {
    size_t lt = text_.rfind("</", at);
    if (lt == std::string_view::npos || at - lt > 256) return {};
    size_t end = lt + 2;
    while (end < text_.size() && !IsSpace(text_[end]) && text_[end] != '>') ++end;
    return "</" + EscapeControl(text_.substr(lt + 2, std::min<size_t>(end - lt - 2, 64))) + ">";
  }

  std::string XmlError(const pugi::xml_parse_result& r, size_t at) const {
    if (r.status == pugi::status_end_element_mismatch) {
      if (Trim(text_.substr(std::min(at, text_.size()))).empty())
        return "an element is not closed before the end";
      if (std::string tag = EndTagNear(at); !tag.empty())
        return tag + " does not close the element open there";
    }
    switch (r.status) {
      case pugi::status_bad_comment:
        return "unterminated or malformed comment";
      case pugi::status_bad_cdata:
        return "unterminated or malformed CDATA section";
      case pugi::status_bad_pi:
        return "malformed processing instruction or XML declaration";
      case pugi::status_bad_doctype:
        return "malformed DOCTYPE";
      case pugi::status_bad_start_element:
        return "malformed or unclosed start tag";
      case pugi::status_bad_attribute:
        return "malformed attribute (values must be quoted)";
      case pugi::status_bad_end_element:
        return "malformed end tag";
      case pugi::status_end_element_mismatch:
        return "an end tag does not match the open element";
      case pugi::status_unrecognized_tag:
        return "unexpected markup";
      case pugi::status_no_document_element:
        return "no root element: not an SVG file";
      default:
        return std::string("not well-formed XML: ") + r.description();
    }
  }

  XmlNode Convert(const pugi::xml_node& n) {
    XmlNode out;
    out.name = n.name();
    out.line = LineOf(n);
    for (pugi::xml_attribute a = n.first_attribute(); a; a = a.next_attribute()) {
      XmlAttr attr;
      attr.name = a.name();
      attr.line = LineOfPointer(a.value(), out.line);
      if (out.Find(attr.name)) Fail(attr.line, "duplicate attribute " + attr.name);
      std::string_view raw = a.value();
      if (raw.find('<') != std::string_view::npos)
        Fail(attr.line, "'<' inside the value of attribute " + attr.name);
      attr.value = Decode(raw, attr.line);
      out.attrs.push_back(std::move(attr));
    }
    return out;
  }

  // Character and entity references in `raw`; the text entities add counts
  // against the expansion limit.
  std::string Decode(std::string_view raw, int line) {
    std::string out;
    out.reserve(raw.size());
    for (size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] != '&') {
        size_t amp = std::min(raw.find('&', i), raw.size());
        out.append(raw.substr(i, amp - i));
        i = amp - 1;
        continue;
      }
      size_t semi = raw.find(';', i);
      if (semi == std::string_view::npos || semi - i > 64)
        Fail(line, "'&' not followed by an entity reference");
      std::string_view ent = raw.substr(i + 1, semi - i - 1);
      if (!ent.empty() && ent[0] == '#') {
        uint32_t cp = 0;
        bool hex = ent.size() > 1 && (ent[1] == 'x' || ent[1] == 'X');
        std::string_view digits = ent.substr(hex ? 2 : 1);
        auto r = std::from_chars(digits.data(), digits.data() + digits.size(), cp, hex ? 16 : 10);
        if (digits.empty() || r.ec != std::errc() || r.ptr != digits.data() + digits.size() ||
            cp == 0 || cp > 0x10FFFF)
          Fail(line, "bad character reference &" + EscapeControl(ent) + ";");
        AppendUtf8(out, cp);
      } else if (ent == "amp") {
        out += '&';
      } else if (ent == "lt") {
        out += '<';
      } else if (ent == "gt") {
        out += '>';
      } else if (ent == "quot") {
        out += '"';
      } else if (ent == "apos") {
        out += '\'';
      } else if (auto it = entities_.find(std::string(ent)); it != entities_.end()) {
        expanded_ += static_cast<int64_t>(it->second.size());
        if (expanded_ > limits_.maxEntityBytes)
          Fail(line, "entity expansion passes its limit of " +
                         std::to_string(limits_.maxEntityBytes) +
                         " bytes (nested entities, \"billion laughs\"?); expand the entities "
                         "before reading the file");
        out += it->second;
      } else {
        Fail(line, "unknown entity &" + EscapeControl(ent) + ";");
      }
      i = semi;
    }
    return out;
  }

  // General entities declared in the internal subset, <!ENTITY name "value">,
  // each value decoded with the entities declared before it.
  void ReadDoctype(const pugi::xml_node& doctype) {
    std::string_view s = doctype.value();
    const int line = LineOfPointer(doctype.value(), 1);
    size_t open = s.find('[');
    if (open == std::string_view::npos) return;
    size_t pos = open + 1;
    while ((pos = s.find("<!ENTITY", pos)) != std::string_view::npos) {
      pos += 8;
      auto skipSpace = [&] {
        while (pos < s.size() && IsSpace(s[pos])) ++pos;
      };
      skipSpace();
      const bool parameter = pos < s.size() && s[pos] == '%';
      if (parameter) ++pos, skipSpace();
      size_t start = pos;
      while (pos < s.size() && !IsSpace(s[pos]) && s[pos] != '"' && s[pos] != '\'' && s[pos] != '>')
        ++pos;
      std::string ent(s.substr(start, pos - start));
      skipSpace();
      if (ent.empty() || pos >= s.size() || (s[pos] != '"' && s[pos] != '\'')) continue;
      const char quote = s[pos];
      size_t end = s.find(quote, pos + 1);
      if (end == std::string_view::npos) Fail(line, "unterminated entity value");
      std::string value =
          Decode(s.substr(pos + 1, end - pos - 1), LineOfPointer(s.data() + pos, line));
      pos = end + 1;
      if (!parameter) entities_.emplace(ent, std::move(value));
    }
  }

  std::string_view text_;
  Source src_;
  const InputLimits& limits_;
  std::vector<size_t> newlines_;
  std::vector<char> buffer_;
  std::unordered_map<std::string, std::string> entities_;
  int64_t expanded_ = 0;
};

}  // namespace

void Source::Fail(int line, const std::string& what) const {
  ThrowData(name_ + ":" + std::to_string(line) + ": " + what);
}

void Source::FailLimit(Limit which, int line, const std::string& what) const {
  throw LimitExceeded(which, name_ + ":" + std::to_string(line) + ": " + what);
}

void Source::FailIn(const XmlNode& node, const XmlAttr& a, size_t offset,
                    const std::string& what) const {
  offset = std::min(offset, a.value.size());
  int line =
      a.line + static_cast<int>(std::count(
                   a.value.begin(), a.value.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
  std::string near = offset < a.value.size()
                         ? " at " + Quote(std::string_view(a.value).substr(
                                        offset, std::min<size_t>(12, a.value.size() - offset)))
                         : " at the end";
  Fail(line, "<" + node.name + "> " + a.name + ": " + what + near);
}

std::vector<XmlNode> ReadXml(std::string_view text, const std::string& name,
                             const InputLimits& limits) {
  return XmlReader(text, name, limits).Parse();
}

}  // namespace penrelief::toolpath::svg
