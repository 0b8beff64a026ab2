// Placement of a drawing on the machine's drawable area: fitted, centred or
// at its own scale, widths scaled with the geometry.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/format.h"
#include "toolpath/toolpath.h"

namespace penrelief::toolpath {

ToolpathParams ResolveParams(ToolpathParams p, double penWidthMm) {
  if (p.minLengthMm < 0) p.minLengthMm = penWidthMm / 4;
  if (p.simplifyToleranceMm < 0) p.simplifyToleranceMm = penWidthMm / 4;
  return p;
}

Placement PlaceOnArea(const Drawing& drawing, const machine::MachineProfile& m) {
  Placement pl;
  pl.rotationDeg = m.rotationDeg;
  const bool turned = m.rotationDeg == 90 || m.rotationDeg == 270;
  const double w = turned ? drawing.pageHeightMm : drawing.pageWidthMm;
  const double h = turned ? drawing.pageWidthMm : drawing.pageHeightMm;
  const double availW = m.areaWidthMm - 2 * m.marginMm, availH = m.areaHeightMm - 2 * m.marginMm;
  if (!(w > 0 && h > 0))
    ThrowData("the drawing has an empty page (" + FormatNumber(w) + " x " + FormatNumber(h) +
              " mm)");
  if (m.fit == machine::PageFit::Fit) {
    pl.scale = std::min(availW / w, availH / h);
  } else if (w > availW + 1e-9 || h > availH + 1e-9) {
    ThrowData("the drawing's page (" + FormatNumber(w) + " x " + FormatNumber(h) +
              " mm) does not fit the drawable area inside the margins (" + FormatNumber(availW) +
              " x " + FormatNumber(availH) + " mm) of " + m.path + "; set page.fit = \"fit\"");
  }
  pl.offsetMm = {m.marginMm, m.marginMm};
  if (m.center) pl.offsetMm += glm::dvec2(availW - w * pl.scale, availH - h * pl.scale) * 0.5;
  return pl;
}

Drawing ApplyPlacement(const Drawing& d, const Placement& pl, const machine::MachineProfile&) {
  Drawing out = d;
  const double W = d.pageWidthMm, H = d.pageHeightMm;
  for (glm::dvec2& p : out.pts) {
    glm::dvec2 r = p;
    switch (pl.rotationDeg) {
      case 90:
        r = {H - p.y, p.x};
        break;
      case 180:
        r = {W - p.x, H - p.y};
        break;
      case 270:
        r = {p.y, W - p.x};
        break;
      default:
        break;
    }
    p = r * pl.scale + pl.offsetMm;
  }
  for (float& w : out.widthMm) w = static_cast<float>(w * pl.scale);
  const bool turned = pl.rotationDeg == 90 || pl.rotationDeg == 270;
  out.pageWidthMm = (turned ? H : W) * pl.scale;
  out.pageHeightMm = (turned ? W : H) * pl.scale;
  return out;
}

void CheckPlacedDrawing(const Drawing& d, const machine::MachineProfile& m) {
  constexpr double kSlack = 4e-4;
  for (size_t li = 0; li < d.lines.size(); ++li) {
    const Drawing::Line& l = d.lines[li];
    for (uint32_t k = l.first; k < l.first + l.count; ++k) {
      const glm::dvec2 p = d.pts[k];
      if (!std::isfinite(p.x) || !std::isfinite(p.y))
        ThrowData("line " + std::to_string(li + 1) + " of the drawing has a point (vertex " +
                  std::to_string(k - l.first + 1) +
                  ") that is not a finite number once placed on the area: the input's "
                  "coordinates or transforms overflow (NaN or infinity)");
      if (p.x < -kSlack || p.y < -kSlack || p.x > m.areaWidthMm + kSlack ||
          p.y > m.areaHeightMm + kSlack)
        ThrowData("line " + std::to_string(li + 1) + " of the drawing reaches (" +
                  FormatNumber(p.x) + ", " + FormatNumber(p.y) +
                  ") mm on the area, outside the drawable area of " + m.path + " (0..." +
                  FormatNumber(m.areaWidthMm) + " x 0..." + FormatNumber(m.areaHeightMm) +
                  " mm): the drawing has geometry beyond its page");
      const double w = d.widthMm[k];
      if (!std::isfinite(w) || w < 0 || w > kMaxWidthMm)
        ThrowData("line " + std::to_string(li + 1) + " of the drawing is " + FormatNumber(w) +
                  " mm wide on the area; widths must be finite and at most " +
                  FormatNumber(kMaxWidthMm) + " mm");
    }
  }
}

}  // namespace penrelief::toolpath
