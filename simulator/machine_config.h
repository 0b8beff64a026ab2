// The virtual machine a machine profile describes.
#pragma once

#include "machine/profile.h"
#include "simulator/simulator.h"

namespace penrelief::sim {

// Rates, accelerations, travel, pen and link from the profile; the canvas
// covers the drawable area, oriented from the origin corner.
SimConfig ConfigFromMachine(const machine::MachineProfile& m);

}  // namespace penrelief::sim
