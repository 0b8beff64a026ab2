// A plot through the simulator in this process (virtual clock, no pty).
#pragma once

#include <memory>

#include "drivers/gcode_job.h"
#include "drivers/plot.h"
#include "drivers/transport.h"
#include "machine/profile.h"
#include "simulator/simulator.h"

namespace penrelief::testing {

// Plots `job` on `device` through its in-process link.
inline drivers::PlotResult PlotOn(sim::Simulator& device, const drivers::GcodeJob& job,
                                  const drivers::PlotOptions& opt) {
  std::unique_ptr<drivers::Transport> link = drivers::OpenSimulator(device);
  return drivers::PlotJob(*link, job, opt);
}

// The same with the plot's defaults for machine `m`.
inline drivers::PlotResult PlotOn(sim::Simulator& device, const drivers::GcodeJob& job,
                                  const machine::MachineProfile& m) {
  drivers::PlotOptions opt;
  opt.machine = m;
  return PlotOn(device, job, opt);
}

}  // namespace penrelief::testing
