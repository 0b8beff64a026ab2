#include "render/scene/machine_view.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.h"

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
  if (std::optional<std::string> why = PenTooWide(s))
    ThrowUsage(machine.name + ": the machine's pen, style.pen_width_mm " + *why);
  return s;
}

}  // namespace penrelief::scene
