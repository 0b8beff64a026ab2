// Text formatting shared by the writers: numbers for messages, XML escapes.
#pragma once

#include <cstdio>
#include <string>

namespace penrelief {

// The shortest "%g" form (50, 0.01, 1.5e+06), for messages.
inline std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Seconds as m:ss, or h:mm:ss from an hour on (negative or NaN as 0:00).
inline std::string FormatClock(double s) {
  if (!(s >= 0)) s = 0;
  long t = static_cast<long>(s + 0.5);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}

// Text safe in XML character data and attribute values.
inline std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

}  // namespace penrelief
