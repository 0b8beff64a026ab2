#include "drivers/grbl_protocol.h"

#include <cstdlib>

namespace penrelief::drivers {
namespace {

// Parses "a,b,c" into up to `n` doubles; returns how many it read.
int ParseList(std::string_view s, double* out, int n) {
  std::string buf(s);
  const char* p = buf.c_str();
  int i = 0;
  while (i < n && *p) {
    char* end = nullptr;
    out[i] = std::strtod(p, &end);
    if (end == p) break;
    ++i;
    p = end;
    if (*p == ',') ++p;
  }
  return i;
}

GrblStatus ParseStatus(std::string_view body) {
  GrblStatus st;
  bool wpos = false;
  double pos[3] = {0, 0, 0};
  size_t start = 0;
  int field = 0;
  while (start <= body.size()) {
    size_t bar = body.find('|', start);
    std::string_view f = body.substr(start, bar == std::string_view::npos ? bar : bar - start);
    if (field == 0) {
      st.state = std::string(f);
    } else if (f.rfind("MPos:", 0) == 0 || f.rfind("WPos:", 0) == 0) {
      wpos = f[0] == 'W';
      st.hasPosition = ParseList(f.substr(5), pos, 3) >= 2;
    } else if (f.rfind("WCO:", 0) == 0) {
      st.hasWco = ParseList(f.substr(4), st.wco, 3) >= 2;
    } else if (f.rfind("Bf:", 0) == 0) {
      double bf[2];
      if (ParseList(f.substr(3), bf, 2) == 2) {
        st.blocksFree = static_cast<int>(bf[0]);
        st.bytesFree = static_cast<int>(bf[1]);
      }
    }
    ++field;
    if (bar == std::string_view::npos) break;
    start = bar + 1;
  }
  for (int i = 0; i < 3; ++i) st.mpos[i] = pos[i] + (wpos && st.hasWco ? st.wco[i] : 0.0);
  return st;
}

}  // namespace

GrblReply ParseReply(std::string_view line) {
  GrblReply r;
  r.text = std::string(line);
  if (line == "ok") {
    r.kind = ReplyKind::Ok;
  } else if (line.rfind("error:", 0) == 0) {
    r.kind = ReplyKind::Error;
    r.code = std::atoi(r.text.c_str() + 6);
  } else if (line.rfind("ALARM:", 0) == 0) {
    r.kind = ReplyKind::Alarm;
    r.code = std::atoi(r.text.c_str() + 6);
  } else if (line.size() >= 2 && line.front() == '<' && line.back() == '>') {
    r.kind = ReplyKind::Status;
    r.status = ParseStatus(line.substr(1, line.size() - 2));
  } else if (line.rfind("Grbl ", 0) == 0 || line.rfind("GrblHAL ", 0) == 0) {
    r.kind = ReplyKind::Banner;
  } else if (line.size() >= 2 && line.front() == '[') {
    r.kind = ReplyKind::Message;
  }
  return r;
}

}  // namespace penrelief::drivers
