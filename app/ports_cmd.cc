// penrelief ports: serial ports and USB devices, plotter controllers first.
#include <cstdio>

#include "app/cli.h"
#include "drivers/discovery.h"

namespace penrelief::app {

CommandSpec PortsSpec() {
  CommandSpec spec{"ports", "penrelief ports", 0, {}, {}, {}};
  spec.brief = "list serial ports and USB devices, plotter controllers first";
  spec.summary = "List serial ports and USB devices, plotter controllers first.";
  return spec;
}

int RunPorts(const std::vector<std::string>& args) {
  ParseArgs(PortsSpec(), args);
  drivers::PortList list;
  drivers::ListSerialPorts(list);
  drivers::ListUsbDevices(list);
  std::fputs(drivers::FormatPortList(list).c_str(), stdout);
  return 0;
}

}  // namespace penrelief::app
