#include "toolpath/strokes_json.h"

#include <cmath>
#include <cstdlib>
#include <map>

#include "core/atomic_file.h"
#include "core/error.h"

namespace penrelief {

namespace {

constexpr double kMmPerPt = 25.4 / 72.0;

// A recursive-descent reader over the dump's grammar (JSON), keeping the line
// number for messages.
class Reader {
 public:
  Reader(std::string_view text, const std::string& name) : s_(text), name_(name) {}

  [[noreturn]] void Fail(const std::string& what) const {
    ThrowData(name_ + ":" + std::to_string(line_) + ": " + what);
  }
  void Space() {
    while (i_ < s_.size() &&
           (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) {
      if (s_[i_] == '\n') ++line_;
      ++i_;
    }
  }
  bool Peek(char c) {
    Space();
    return i_ < s_.size() && s_[i_] == c;
  }
  void Expect(char c) {
    if (!Peek(c))
      Fail(std::string("expected '") + c + "'" +
           (i_ < s_.size() ? std::string(", found '") + s_[i_] + "'" : ", found the end"));
    ++i_;
  }
  bool Accept(char c) {
    if (!Peek(c)) return false;
    ++i_;
    return true;
  }
  std::string String() {
    Expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') {
        if (++i_ >= s_.size()) break;
        const char e = s_[i_];
        out += e == 'n' ? '\n' : e == 't' ? '\t' : e;
        if (e == 'u') i_ += 4;
      } else {
        if (s_[i_] == '\n') Fail("a string runs past the end of its line");
        out += s_[i_];
      }
      ++i_;
    }
    if (i_ >= s_.size()) Fail("a string is not closed");
    ++i_;
    return out;
  }
  double Number() {
    Space();
    const std::string tok(s_.substr(i_, std::min<size_t>(64, s_.size() - i_)));
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str()) Fail("expected a number");
    if (!std::isfinite(v)) Fail("a number is not finite");
    i_ += static_cast<size_t>(end - tok.c_str());
    return v;
  }
  // Skips any value.
  void Skip() {
    Space();
    if (i_ >= s_.size()) Fail("expected a value, found the end");
    const char c = s_[i_];
    if (c == '"') {
      String();
    } else if (c == '{') {
      ++i_;
      if (Accept('}')) return;
      do {
        String();
        Expect(':');
        Skip();
      } while (Accept(','));
      Expect('}');
    } else if (c == '[') {
      ++i_;
      if (Accept(']')) return;
      do Skip();
      while (Accept(','));
      Expect(']');
    } else if (s_.substr(i_, 4) == "true" || s_.substr(i_, 4) == "null") {
      i_ += 4;
    } else if (s_.substr(i_, 5) == "false") {
      i_ += 5;
    } else {
      Number();
    }
  }
  void End() {
    Space();
    if (i_ != s_.size()) Fail("unexpected text after the document");
  }

 private:
  std::string_view s_;
  const std::string& name_;
  size_t i_ = 0;
  int line_ = 1;
};

}  // namespace

Drawing ParseStrokesJson(std::string_view text, const std::string& name) {
  Reader r(text, name);
  Drawing d;
  double widthScale = kMmPerPt;
  bool havePage = false;
  std::map<std::string, uint16_t> layerOf;
  std::vector<glm::dvec2> pts;
  std::vector<float> widths;
  r.Expect('{');
  if (!r.Accept('}')) {
    do {
      const std::string key = r.String();
      r.Expect(':');
      if (key == "page_mm") {
        r.Expect('[');
        d.pageWidthMm = r.Number();
        r.Expect(',');
        d.pageHeightMm = r.Number();
        r.Expect(']');
        if (!(d.pageWidthMm > 0 && d.pageHeightMm > 0))
          r.Fail("page_mm must be two positive sizes");
        havePage = true;
      } else if (key == "width_unit") {
        const std::string unit = r.String();
        if (unit == "pt")
          widthScale = kMmPerPt;
        else if (unit == "mm")
          widthScale = 1.0;
        else
          r.Fail("width_unit \"" + unit + "\" is not \"pt\" or \"mm\"");
      } else if (key == "strokes") {
        r.Expect('[');
        if (!r.Accept(']')) {
          do {
            std::string cls = "strokes";
            pts.clear();
            widths.clear();
            r.Expect('{');
            if (!r.Accept('}')) {
              do {
                const std::string k = r.String();
                r.Expect(':');
                if (k == "class") {
                  cls = r.String();
                } else if (k == "points") {
                  r.Expect('[');
                  if (!r.Accept(']')) {
                    do {
                      r.Expect('[');
                      const double x = r.Number();
                      r.Expect(',');
                      const double y = r.Number();
                      r.Expect(',');
                      const double w = r.Number();
                      r.Expect(']');
                      if (w < 0) r.Fail("a stroke width is negative");
                      pts.emplace_back(x, y);
                      widths.push_back(static_cast<float>(w * widthScale));
                    } while (r.Accept(','));
                    r.Expect(']');
                  }
                } else {
                  r.Skip();
                }
              } while (r.Accept(','));
              r.Expect('}');
            }
            auto [it, added] = layerOf.try_emplace(cls, static_cast<uint16_t>(d.layers.size()));
            if (added) d.layers.push_back(cls);
            if (pts.size() >= 2) {
              d.lines.push_back({static_cast<uint32_t>(d.pts.size()),
                                 static_cast<uint32_t>(pts.size()), it->second});
              d.pts.insert(d.pts.end(), pts.begin(), pts.end());
              d.widthMm.insert(d.widthMm.end(), widths.begin(), widths.end());
            }
          } while (r.Accept(','));
          r.Expect(']');
        }
      } else {
        r.Skip();
      }
    } while (r.Accept(','));
  }
  r.Expect('}');
  r.End();
  if (!havePage) ThrowData(name + ": no page_mm: not a penrelief stroke dump");
  return d;
}

Drawing ReadStrokesJson(const std::string& path) {
  return ParseStrokesJson(ReadFile(path), path);
}

}  // namespace penrelief
