// A scene made for one plotter (render --machine): the page becomes the
// machine's drawable area less its margins (turned with its page rotation),
// and the hachures' pen is the machine's pen. A map (orthographic view) keeps
// its scale and shows more ground.
#pragma once

#include "machine/profile.h"
#include "render/scene/scene.h"

namespace penrelief::scene {

Scene SceneForMachine(const Scene& scene, const machine::MachineProfile& machine);

}  // namespace penrelief::scene
