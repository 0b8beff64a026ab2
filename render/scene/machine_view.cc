#include "render/scene/machine_view.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/color.h"
#include "core/error.h"
#include "core/safe_text.h"
#include "machine/gcode_header.h"

namespace penrelief::scene {

Scene SceneForMachine(const Scene& scene, const machine::MachineProfile& machine) {
  Scene s = scene;
  double w = std::max(1.0, machine.areaWidthMm - 2.0 * machine.marginMm);
  double h = std::max(1.0, machine.areaHeightMm - 2.0 * machine.marginMm);
  if (machine.rotationDeg == 90 || machine.rotationDeg == 270) std::swap(w, h);
  if (s.view.orthographic) {
    // A map keeps its scale: the same millimetres per pixel, more pixels.
    terrain::Camera before(scene.view, {0, 0});
    s.view.widthPx = std::max(1, static_cast<int>(std::lround(w / before.mmPerPx())));
    s.view.heightPx = std::max(1, static_cast<int>(std::lround(h / before.mmPerPx())));
  }
  s.view.pageWidthMm = w;
  s.view.pageHeightMm = h;
  s.hachures.penWidthMm = machine.penWidthMm;
  if (!s.layerPens.empty()) DrawForPens(s, machine);
  if (std::optional<std::string> why = PenTooWide(s))
    ThrowUsage(machine.name + ": the machine's pen, style.pen_width_mm " + *why);
  return s;
}

std::vector<int> LayerPenIndices(const Scene& scene, const machine::MachineProfile& machine) {
  std::vector<int> pens(lines::kStrokeClassCount, 0);
  for (const auto& [layer, name] : scene.layerPens) {
    const int pen = machine::FindPen(machine, name);
    if (pen < 0)
      ThrowUsage(scene.path + ": pens." + layer + " = " + Quote(name) + " is not a pen of " +
                 machine.path +
                 (machine.namedPens ? ", which has " + machine::PenNames(machine)
                                    : ", which has one [pen] and no [[pens]]"));
    for (int c = 0; c < lines::kStrokeClassCount; ++c)
      if (layer == lines::StrokeClassName(static_cast<lines::StrokeClass>(c))) pens[c] = pen;
  }
  for (const std::string& name : scene.penOrder)
    if (machine::FindPen(machine, name) < 0)
      ThrowUsage(scene.path + ": pens.order names " + Quote(name) + ", not a pen of " +
                 machine.path + " (" + machine::PenNames(machine) + ")");
  return pens;
}

void DrawForPens(Scene& s, const machine::MachineProfile& machine) {
  const std::vector<int> pen = LayerPenIndices(s, machine);
  auto width = [&](lines::StrokeClass c) {
    return machine.pens[static_cast<size_t>(pen[static_cast<int>(c)])].widthMm;
  };
  // The hachures' spacing follows their pen; the skeleton and the rivers start at their pens'
  // width.
  s.hachures.penWidthMm = width(lines::StrokeClass::FormLine);
  s.hachures.skeletonPenMm = width(lines::StrokeClass::Skeleton);
  s.hachures.riverPenMm = width(lines::StrokeClass::Water);
  // The silhouettes are a whole number of their pen's passes wide.
  const double bold = width(lines::StrokeClass::Silhouette);
  const double passes =
      std::max(1.0, std::round(s.style.silhouetteWidthPt * terrain::kMmPerPt / bold));
  s.style.silhouetteWidthPt = passes * bold / terrain::kMmPerPt;
}

std::vector<lines::SvgPen> PenLayers(const Scene& scene, const machine::MachineProfile& m,
                                     const lines::StrokeSet& visible) {
  const std::vector<int> classPen = LayerPenIndices(scene, m);
  std::vector<int> used;
  for (const lines::StrokeSet::Stroke& s : visible.strokes) {
    const int p = classPen[static_cast<size_t>(s.cls)];
    if (std::find(used.begin(), used.end(), p) == used.end()) used.push_back(p);
  }
  std::vector<lines::SvgPen> pens;
  const std::vector<int> order = machine::PenOrder(m, used, scene.penOrder);
  for (size_t k = 0; k < order.size(); ++k) {
    const machine::Pen& pen = m.pens[static_cast<size_t>(order[k])];
    lines::SvgPen sp{machine::LayerLabel(pen, k), HexColor(pen.color), 0};
    for (int c = 0; c < lines::kStrokeClassCount; ++c)
      if (classPen[static_cast<size_t>(c)] == order[k]) sp.classes |= 1u << c;
    pens.push_back(sp);
  }
  return pens;
}

}  // namespace penrelief::scene
