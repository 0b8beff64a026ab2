// A scene made for one plotter (render --machine): the page becomes the
// machine's drawable area less its margins (turned with its page rotation),
// and the hachures' pen is the machine's pen. A map (orthographic view) keeps
// its scale and shows more ground.
#pragma once

#include <vector>

#include "machine/profile.h"
#include "render/lines/stroke_io.h"
#include "render/scene/scene.h"

namespace penrelief::scene {

// With [pens], DrawForPens too.
Scene SceneForMachine(const Scene& scene, const machine::MachineProfile& machine);

// Each stroke class's pen (index into machine.pens) as the scene's [pens]
// maps it, pen 0 where it does not; a pen the profile lacks (in a layer's
// mapping or pens.order) is a usage Error naming the key and the profile's pens.
std::vector<int> LayerPenIndices(const Scene& scene, const machine::MachineProfile& machine);

// The drawing made for each layer's own pen: the hachures' spacing from
// their pen, the silhouettes a whole number of their pen's passes wide, the
// skeleton and rivers from their pens' widths, and the hachures' tone
// leaving out the ink other pens lay.
void DrawForPens(Scene& scene, const machine::MachineProfile& machine);

// The drawing's pens in their drawing order (machine::PenOrder of those the
// visible strokes use), one SVG layer each: labelled as machine::LayerLabel
// says, in the pen's colour, with the stroke classes [pens] gives it.
std::vector<lines::SvgPen> PenLayers(const Scene& scene, const machine::MachineProfile& machine,
                                     const lines::StrokeSet& visible);

}  // namespace penrelief::scene
