// G-code for GRBL pen plotters, its round trip, the plan as SVG, and the plot
// time as the firmware's planner would take.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/format.h"
#include "machine/gcode_header.h"
#include "toolpath/toolpath.h"

namespace penrelief::toolpath {

namespace {

void AppendF(std::string& out, const char* fmt, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, a);
  out += buf;
}

// Appends v with exactly three decimals ("-0.000" prints as "0.000"); the
// integer path is several times faster than printf on million-line jobs.
void AppendFixed3(std::string& out, double v) {
  long long milli = std::llround(v * 1000.0);
  if (milli < 0) {
    out += '-';
    milli = -milli;
  }
  char buf[24];
  int n = 0;
  const long long whole = milli / 1000;
  const int frac = static_cast<int>(milli % 1000);
  long long w = whole;
  do {
    buf[n++] = static_cast<char>('0' + w % 10);
    w /= 10;
  } while (w > 0);
  while (n > 0) out += buf[--n];
  out += '.';
  out += static_cast<char>('0' + frac / 100);
  out += static_cast<char>('0' + frac / 10 % 10);
  out += static_cast<char>('0' + frac % 10);
}

// "X1.234 Y5.678" with fixed decimals.
std::string Xy(double x, double y) {
  if (std::fabs(x) < 5e-4) x = 0;
  if (std::fabs(y) < 5e-4) y = 0;
  std::string out = "X";
  AppendFixed3(out, x);
  out += " Y";
  AppendFixed3(out, y);
  return out;
}

std::string Seconds(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "G4 P%.3f", ms / 1000.0);
  return buf;
}

void PenUp(const machine::MachineProfile& m, std::string& out) {
  if (m.penKind == machine::PenKind::ZAxis) {
    AppendF(out, "G0 Z%.3f\n", m.zUpMm);
  } else if (m.servoUpS == 0) {
    out += "M5\n";
  } else {
    out += "M3 S" + std::to_string(m.servoUpS) + "\n";
  }
  if (m.penUpDwellMs > 0) out += Seconds(m.penUpDwellMs) + "\n";
}

void PenDown(const machine::MachineProfile& m, std::string& out) {
  if (m.penKind == machine::PenKind::ZAxis) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "G1 Z%.3f F%.0f\n", m.zDownMm, m.zFeedMmMin);
    out += buf;
  } else {
    out += "M3 S" + std::to_string(m.servoDownS) + "\n";
  }
  if (m.penDownDwellMs > 0) out += Seconds(m.penDownDwellMs) + "\n";
}

// Machine-coordinate bounds of the drawable area.
void Bounds(const machine::MachineProfile& m, double& x0, double& x1, double& y0, double& y1) {
  x0 = m.xSign > 0 ? 0.0 : -m.areaWidthMm;
  x1 = m.xSign > 0 ? m.areaWidthMm : 0.0;
  y0 = m.ySign > 0 ? 0.0 : -m.areaHeightMm;
  y1 = m.ySign > 0 ? m.areaHeightMm : 0.0;
}

}  // namespace

namespace {

// Machine x, y of an area point, clamped onto the area: within rounding of
// the edge is on it, so no printed digit leaves the area.
struct ToMachine {
  const machine::MachineProfile& m;
  double x0, x1, y0, y1;
  std::string operator()(glm::dvec2 p) const {
    double mx, my;
    machine::AreaToMachine(m, p.x, p.y, mx, my);
    return Xy(std::clamp(mx, x0, x1), std::clamp(my, y0, y1));
  }
};

// Every point of the plan (and the park position) on the area, before the first byte.
void CheckPlanOnArea(const PenPlan& plan, const machine::MachineProfile& m, const ToMachine& to) {
  constexpr double kSlack = 5e-4;  // what rounding to 3 decimals may move a point
  for (size_t pi = 0; pi < plan.paths.size(); ++pi)
    for (const glm::dvec2& p : plan.paths[pi].pts) {
      double mx, my;
      machine::AreaToMachine(m, p.x, p.y, mx, my);
      if (!std::isfinite(mx) || !std::isfinite(my) || mx < to.x0 - kSlack || mx > to.x1 + kSlack ||
          my < to.y0 - kSlack || my > to.y1 + kSlack)
        ThrowData("path " + std::to_string(pi + 1) + " reaches X" + FormatNumber(mx) + " Y" +
                  FormatNumber(my) + ", outside the drawable area X[" + FormatNumber(to.x0) + ", " +
                  FormatNumber(to.x1) + "] Y[" + FormatNumber(to.y0) + ", " + FormatNumber(to.y1) +
                  "] mm of " + m.path);
    }
}

// Paths [first, first + count) with pen-profile `m` (its feed and dwells).
void EmitPaths(const PenPlan& plan, size_t first, size_t count, const machine::MachineProfile& m,
               const ToMachine& to, std::string& out) {
  char feed[32];
  std::snprintf(feed, sizeof feed, " F%.0f", m.drawFeedMmMin);
  std::string xy;
  for (size_t pi = first; pi < first + count; ++pi) {
    const PenPath& path = plan.paths[pi];
    if (path.pts.empty()) continue;
    std::string last = to(path.pts[0]);
    out += "G0 " + last + "\n";
    PenDown(m, out);
    bool firstMove = true;
    for (size_t i = 1; i < path.pts.size(); ++i) {
      xy = to(path.pts[i]);
      if (xy == last) continue;
      out += "G1 ";
      out += xy;
      if (firstMove) out += feed;
      out += '\n';
      firstMove = false;
      last.swap(xy);
    }
    PenUp(m, out);
  }
}

}  // namespace

std::string EmitGcode(const PenPlan& plan, const machine::MachineProfile& m) {
  double x0, x1, y0, y1;
  Bounds(m, x0, x1, y0, y1);
  const ToMachine to{m, x0, x1, y0, y1};
  CheckPlanOnArea(plan, m, to);
  std::vector<PlanPart> parts = plan.parts;
  if (parts.empty()) parts.push_back({0, 0, plan.paths.size()});
  std::string out;
  out.reserve(plan.paths.size() * 64 + 256);
  out += machine::HeaderLine(m);
  out += "G21 G90\n";
  PenUp(machine::ForPen(m, static_cast<size_t>(parts[0].pen)), out);
  for (size_t k = 0; k < parts.size(); ++k) {
    const machine::MachineProfile pen = machine::ForPen(m, static_cast<size_t>(parts[k].pen));
    if (k > 0) out += "G0 " + Xy(m.parkXMm, m.parkYMm) + "\n";  // the pen is up: park
    if (m.namedPens)
      out += machine::PenLine(m.pens[static_cast<size_t>(parts[k].pen)], k, parts.size());
    if (k > 0) out += "M0\n";
    EmitPaths(plan, parts[k].first, parts[k].count, pen, to, out);
  }
  double hx, hy;
  machine::AreaToMachine(m, plan.homeMm.x, plan.homeMm.y, hx, hy);
  out += "G0 " + Xy(hx, hy) + "\n";
  out += "M2\n";
  return out;
}

namespace {

// The modal state PenDownPolylines follows: G0/G1, G90/G91, G20/G21.
struct ReadModal {
  int motion = 0;
  bool relative = false, inch = false;
};

// The words of one block that move the pen or the axes.
struct BlockWords {
  bool hasX = false, hasY = false, hasZ = false, m3 = false, m5 = false;
  double nx = 0, ny = 0, nz = 0, s = -1;
};

// Reads one line's words (after ';' and inside parentheses are comments); G words
// update `modal`.
BlockWords ReadBlock(std::string line, ReadModal& modal) {
  BlockWords w;
  if (size_t c = line.find(';'); c != std::string::npos) line.resize(c);
  for (size_t i = 0; i < line.size();) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(line[i])));
    if (c == '(') {
      size_t close = line.find(')', i);
      i = close == std::string::npos ? line.size() : close + 1;
      continue;
    }
    if (!std::isalpha(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    char* end = nullptr;
    const double v = std::strtod(line.c_str() + i + 1, &end);
    i = static_cast<size_t>(end - line.c_str());
    if (c == 'G') {
      const int g = static_cast<int>(std::lround(v));
      if (g == 0 || g == 1) modal.motion = g;
      if (g == 90) modal.relative = false;
      if (g == 91) modal.relative = true;
      if (g == 20) modal.inch = true;
      if (g == 21) modal.inch = false;
    } else if (c == 'M') {
      const int mm = static_cast<int>(std::lround(v));
      w.m3 |= mm == 3;
      w.m5 |= mm == 5 || mm == 2 || mm == 30;
    } else if (c == 'X') {
      w.hasX = true, w.nx = v;
    } else if (c == 'Y') {
      w.hasY = true, w.ny = v;
    } else if (c == 'Z') {
      w.hasZ = true, w.nz = v;
    } else if (c == 'S') {
      w.s = v;
    }
  }
  return w;
}

// Whether the pen is down after a block: the servo's M3 S / M5, or Z below the threshold.
bool PenDownAfter(const BlockWords& w, double tz, bool penDown, const machine::MachineProfile& m) {
  if (m.penKind != machine::PenKind::Servo) return tz <= machine::ZPenDownThresholdMm(m);
  bool down = penDown;
  if (w.m5) down = false;
  if (w.m3) down = w.s < 0 ? true : w.s > machine::ServoThresholdS(m);
  return down;
}

}  // namespace

// Reads each block, moves to its target, and collects the G1 moves made while the pen is
// down into polylines on the drawing area.
std::vector<std::vector<glm::dvec2>> PenDownPolylines(const std::string& gcode,
                                                      const machine::MachineProfile& m) {
  std::vector<std::vector<glm::dvec2>> out;
  double x = 0, y = 0, z = m.zUpMm;
  bool penDown = false;
  ReadModal modal;
  size_t pos = 0;
  std::vector<glm::dvec2> cur;
  auto flush = [&]() {
    if (cur.size() >= 2) out.push_back(cur);
    cur.clear();
  };
  auto areaOf = [&](double mx, double my) {
    double ax, ay;
    machine::MachineToArea(m, mx, my, ax, ay);
    return glm::dvec2(ax, ay);
  };
  while (pos < gcode.size()) {
    size_t eol = gcode.find('\n', pos);
    if (eol == std::string::npos) eol = gcode.size();
    const BlockWords w = ReadBlock(gcode.substr(pos, eol - pos), modal);
    pos = eol + 1;
    const double unit = modal.inch ? 25.4 : 1.0;
    const double tx = w.hasX ? (modal.relative ? x + w.nx * unit : w.nx * unit) : x;
    const double ty = w.hasY ? (modal.relative ? y + w.ny * unit : w.ny * unit) : y;
    const double tz = w.hasZ ? (modal.relative ? z + w.nz * unit : w.nz * unit) : z;
    if (const bool down = PenDownAfter(w, tz, penDown, m); down != penDown) {
      flush();
      penDown = down;
    }
    if ((w.hasX || w.hasY) && (tx != x || ty != y)) {
      if (penDown && modal.motion == 1) {
        if (cur.empty()) cur.push_back(areaOf(x, y));
        cur.push_back(areaOf(tx, ty));
      } else {
        flush();
      }
    }
    x = tx, y = ty, z = tz;
  }
  flush();
  return out;
}

std::string EncodePlanSvg(const PenPlan& plan, const machine::MachineProfile& m, bool travelLayer) {
  std::string out;
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out +=
      "<svg xmlns=\"http://www.w3.org/2000/svg\" "
      "xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\" width=\"" +
      FormatNumber(m.areaWidthMm) + "mm\" height=\"" + FormatNumber(m.areaHeightMm) +
      "mm\" viewBox=\"0 0 " + FormatNumber(m.areaWidthMm) + " " + FormatNumber(m.areaHeightMm) +
      "\">\n";
  out += "<title>penrelief plan for " + XmlEscape(m.name) + "</title>\n";
  out += "<rect x=\"0\" y=\"0\" width=\"" + FormatNumber(m.areaWidthMm) + "\" height=\"" +
         FormatNumber(m.areaHeightMm) +
         "\" fill=\"none\" stroke=\"#bbbbbb\" stroke-width=\"0.2\"/>\n";
  auto pt = [](glm::dvec2 p) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3f,%.3f", p.x, p.y);
    return std::string(buf);
  };
  std::vector<PlanPart> parts = plan.parts;
  if (parts.empty()) parts.push_back({0, 0, plan.paths.size()});
  for (size_t k = 0; k < parts.size(); ++k) {
    // A profile with [[pens]]: one layer per pen as LayerLabel names them, in the pen's colour.
    const machine::Pen& pen = m.pens[static_cast<size_t>(parts[k].pen)];
    const std::string label =
        m.namedPens ? machine::LayerLabel(pen, k) : "pen 1 (" + FormatNumber(pen.widthMm) + " mm)";
    out += "<g inkscape:groupmode=\"layer\" inkscape:label=\"" + XmlEscape(label) + "\"" +
           (m.namedPens ? " id=\"pen-" + std::to_string(k + 1) + "\"" : std::string()) +
           " fill=\"none\" stroke=\"" + (m.namedPens ? HexColor(pen.color) : "black") +
           "\" stroke-width=\"" + FormatNumber(pen.widthMm) +
           "\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n";
    for (size_t i = parts[k].first; i < parts[k].first + parts[k].count; ++i) {
      const PenPath& p = plan.paths[i];
      if (p.pts.size() < 2) continue;
      out += "<polyline points=\"";
      for (size_t j = 0; j < p.pts.size(); ++j) out += (j ? " " : "") + pt(p.pts[j]);
      out += "\"/>\n";
    }
    out += "</g>\n";
  }
  if (travelLayer) {
    out +=
        "<g inkscape:groupmode=\"layer\" inkscape:label=\"pen-up moves\" fill=\"none\" "
        "stroke=\"#d02020\" stroke-width=\"0.1\" stroke-dasharray=\"0.5,0.5\">\n";
    glm::dvec2 at = plan.homeMm;
    for (const PenPath& p : plan.paths) {
      if (p.pts.empty()) continue;
      out += "<line x1=\"" + FormatNumber(at.x) + "\" y1=\"" + FormatNumber(at.y) + "\" x2=\"" +
             FormatNumber(p.pts.front().x) + "\" y2=\"" + FormatNumber(p.pts.front().y) + "\"/>\n";
      at = p.pts.back();
    }
    out += "<line x1=\"" + FormatNumber(at.x) + "\" y1=\"" + FormatNumber(at.y) + "\" x2=\"" +
           FormatNumber(plan.homeMm.x) + "\" y2=\"" + FormatNumber(plan.homeMm.y) + "\"/>\n";
    out += "</g>\n";
  }
  out += "</svg>\n";
  return out;
}

}  // namespace penrelief::toolpath
