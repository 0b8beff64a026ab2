// Serial port and USB discovery for `penrelief ports`: the serial ports the
// kernel has (with USB ids libserialport reports), USB devices through libusb,
// and which of them look like plotter controllers.
#pragma once

#include <string>
#include <vector>

namespace penrelief::drivers {

struct SerialPortInfo {
  std::string path;         // /dev/ttyUSB0
  std::string description;  // libserialport's description
  bool usb = false;
  int vid = -1, pid = -1;
  int bus = -1, address = -1;
  std::string manufacturer, product, serial;
};

struct UsbDeviceInfo {
  int bus = -1, address = -1;
  int vid = 0, pid = 0;
  std::string manufacturer, product, serial;  // empty when not readable
  bool stringsRead = false;                   // the device could be opened to read them
};

struct PortList {
  std::vector<SerialPortInfo> ports;
  int legacyUartsSkipped = 0;  // ttyS* and serial8250 slots: never touched (one is the console)
  std::vector<UsbDeviceInfo> usb;
  std::string usbNote;  // why the USB list is empty or partial, if it is
};

// The known plotter controller for a USB id ("CH340 USB-serial", ...), or "".
std::string KnownController(int vid, int pid);

// Serial ports from sysfs with libserialport's details. Legacy UARTs (ttyS*,
// serial8250) are counted, never opened: libserialport's own list opens them,
// and on these machines one is the system console.
void ListSerialPorts(PortList& out);
// USB devices through libusb; strings are read where the device can be opened.
void ListUsbDevices(PortList& out);

// The report `penrelief ports` prints: plotter-like devices first, with their
// serial ports, then every serial port and USB device; says so when none.
std::string FormatPortList(const PortList& list);

}  // namespace penrelief::drivers
