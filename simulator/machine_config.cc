#include "simulator/machine_config.h"

#include "machine/estimate.h"

namespace penrelief::sim {

SimConfig ConfigFromMachine(const machine::MachineProfile& m) {
  SimConfig c;
  c.firmware = machine::FirmwareSettings(m);
  c.penWidthMm = m.penWidthMm;
  if (m.namedPens)
    for (const machine::Pen& p : m.pens)
      c.pens.push_back({p.name, p.widthMm, {p.color.r, p.color.g, p.color.b}});
  c.baud = m.baud;
  c.rxBufferBytes = m.rxBufferBytes;
  c.canvasWidthMm = m.areaWidthMm;
  c.canvasHeightMm = m.areaHeightMm;
  c.originTop = m.origin == machine::Corner::TopLeft || m.origin == machine::Corner::TopRight;
  c.originRight = m.origin == machine::Corner::BottomRight || m.origin == machine::Corner::TopRight;
  return c;
}

}  // namespace penrelief::sim
