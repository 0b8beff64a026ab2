// Input quoted in messages: control characters escaped (\x1b, \x0a), long
// quotes cut, so that an error stays one line and cannot drive the terminal.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace penrelief {

// The most characters of input one message quotes.
constexpr size_t kMaxQuotedChars = 60;

// `s` with every control byte (below 0x20, and 0x7f) written as \xNN, and a
// backslash as \\ when `backslashes`; everything else (UTF-8 included) kept.
inline std::string EscapeBytes(std::string_view s, bool backslashes) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else if (backslashes && c == '\\') {
      out += "\\\\";
    } else {
      out += c;
    }
  }
  return out;
}

// `s` with every control byte and backslash written as \xNN or \\.
inline std::string EscapeControl(std::string_view s) {
  return EscapeBytes(s, true);
}

// A whole message as one printable line: control bytes as \xNN, the rest as it is
// (so that text already quoted with Quote is not escaped twice).
inline std::string OneLine(std::string_view s) {
  return EscapeBytes(s, false);
}

// `s` in double quotes for a message: at most kMaxQuotedChars characters of it
// (then "..."), control characters escaped, an inner quote as \".
inline std::string Quote(std::string_view s) {
  bool cut = false;
  if (s.size() > kMaxQuotedChars) {
    size_t n = kMaxQuotedChars;
    // Never cut a UTF-8 sequence in half.
    while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
    s = s.substr(0, n);
    cut = true;
  }
  std::string out = "\"";
  for (char c : EscapeControl(s)) {
    if (c == '"') out += '\\';
    out += c;
  }
  out += cut ? "\"..." : "\"";
  return out;
}

}  // namespace penrelief
