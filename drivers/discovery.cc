#include "drivers/discovery.h"

#include <libserialport.h>
#include <libusb.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace penrelief::drivers {
namespace {

std::string Hex4(int v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", v & 0xffff);
  return buf;
}

std::string Str(const char* s) {
  return s ? s : "";
}

std::string UsbString(libusb_device_handle* h, uint8_t index) {
  if (index == 0) return "";
  unsigned char buf[256];
  int n = libusb_get_string_descriptor_ascii(h, index, buf, sizeof buf);
  return n > 0 ? std::string(reinterpret_cast<char*>(buf), static_cast<size_t>(n)) : "";
}

std::string Describe(const std::string& manufacturer, const std::string& product,
                     const std::string& serial) {
  std::string s = manufacturer;
  if (!product.empty()) s += (s.empty() ? "" : " ") + product;
  if (!serial.empty()) s += (s.empty() ? "" : ", ") + std::string("serial ") + serial;
  return s;
}

// The serial ports that belong to a USB device: same bus and address, else
// the same ids and serial number.
std::vector<std::string> PortsOf(const PortList& list, const UsbDeviceInfo& d) {
  std::vector<std::string> out;
  for (const SerialPortInfo& p : list.ports) {
    if (!p.usb) continue;
    bool sameSlot = p.bus >= 0 && p.bus == d.bus && p.address == d.address;
    bool sameIds = p.vid == d.vid && p.pid == d.pid && (d.serial.empty() || p.serial == d.serial);
    if (sameSlot || (p.bus < 0 && sameIds)) out.push_back(p.path);
  }
  return out;
}

}  // namespace

std::string KnownController(int vid, int pid) {
  struct Entry {
    int vid, pid;  // pid -1: any product of the vendor
    const char* name;
  };
  static const Entry kKnown[] = {
      {0x1a86, 0x7523, "CH340 USB-serial (GRBL boards, Arduino clones)"},
      {0x0403, 0x6001, "FTDI FT232R USB-serial"},
      {0x0403, 0x6015, "FTDI FT231X USB-serial"},
      {0x2341, -1, "Arduino"},
      {0x0483, 0x5740, "STM32 virtual COM port (grblHAL boards)"},
      {0x04d8, 0xfd92, "EiBotBoard (AxiDraw)"},
  };
  for (const Entry& e : kKnown)
    if (e.vid == vid && (e.pid < 0 || e.pid == pid)) return e.name;
  return "";
}

void ListSerialPorts(PortList& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator("/sys/class/tty", ec)) {
    std::error_code lec;
    fs::path target = fs::read_symlink(e.path(), lec);
    if (lec) continue;
    std::string t = target.string();
    if (t.find("virtual") != std::string::npos) continue;  // consoles, ptys, vcs
    std::string name = e.path().filename().string();
    if (t.find("serial8250") != std::string::npos || name.rfind("ttyS", 0) == 0) {
      ++out.legacyUartsSkipped;
      continue;
    }
    names.push_back("/dev/" + name);
  }
  std::sort(names.begin(), names.end());
  for (const std::string& name : names) {
    SerialPortInfo info;
    info.path = name;
    sp_port* p = nullptr;
    if (sp_get_port_by_name(name.c_str(), &p) == SP_OK) {
      info.description = Str(sp_get_port_description(p));
      if (sp_get_port_transport(p) == SP_TRANSPORT_USB) {
        info.usb = true;
        sp_get_port_usb_vid_pid(p, &info.vid, &info.pid);
        sp_get_port_usb_bus_address(p, &info.bus, &info.address);
        info.manufacturer = Str(sp_get_port_usb_manufacturer(p));
        info.product = Str(sp_get_port_usb_product(p));
        info.serial = Str(sp_get_port_usb_serial(p));
      }
      sp_free_port(p);
    }
    out.ports.push_back(info);
  }
}

void ListUsbDevices(PortList& out) {
  libusb_context* ctx = nullptr;
  if (libusb_init(&ctx) != 0) {
    out.usbNote = "libusb could not start (no USB bus visible)";
    return;
  }
  libusb_device** devs = nullptr;
  ssize_t n = libusb_get_device_list(ctx, &devs);
  if (n < 0) {
    out.usbNote =
        std::string("libusb cannot list devices: ") + libusb_strerror(static_cast<int>(n));
    libusb_exit(ctx);
    return;
  }
  int unreadable = 0;
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(devs[i], &d) != 0) continue;
    UsbDeviceInfo info;
    info.bus = libusb_get_bus_number(devs[i]);
    info.address = libusb_get_device_address(devs[i]);
    info.vid = d.idVendor;
    info.pid = d.idProduct;
    libusb_device_handle* h = nullptr;
    if (libusb_open(devs[i], &h) == 0) {
      info.manufacturer = UsbString(h, d.iManufacturer);
      info.product = UsbString(h, d.iProduct);
      info.serial = UsbString(h, d.iSerialNumber);
      info.stringsRead = true;
      libusb_close(h);
    } else {
      ++unreadable;
    }
    out.usb.push_back(info);
  }
  libusb_free_device_list(devs, 1);
  libusb_exit(ctx);
  if (unreadable > 0)
    out.usbNote = std::to_string(unreadable) +
                  " USB device(s) could not be opened to read their names (permissions)";
}

std::string FormatPortList(const PortList& list) {
  std::string s;
  // Plotter-like devices: known USB ids, from libusb or from a serial port.
  std::vector<std::string> plotterLines;
  std::vector<std::string> claimed;
  for (const UsbDeviceInfo& d : list.usb) {
    std::string known = KnownController(d.vid, d.pid);
    if (known.empty()) continue;
    std::vector<std::string> ports = PortsOf(list, d);
    std::string line = "  " + Hex4(d.vid) + ":" + Hex4(d.pid) + " " + known;
    std::string names = Describe(d.manufacturer, d.product, d.serial);
    if (!names.empty()) line += " (" + names + ")";
    line += ports.empty() ? ": no serial port bound" : ": ";
    for (size_t i = 0; i < ports.size(); ++i) line += (i ? ", " : "") + ports[i];
    plotterLines.push_back(line);
    claimed.insert(claimed.end(), ports.begin(), ports.end());
  }
  for (const SerialPortInfo& p : list.ports) {
    if (!p.usb || KnownController(p.vid, p.pid).empty()) continue;
    if (std::find(claimed.begin(), claimed.end(), p.path) != claimed.end()) continue;
    plotterLines.push_back("  " + Hex4(p.vid) + ":" + Hex4(p.pid) + " " +
                           KnownController(p.vid, p.pid) + ": " + p.path);
  }
  s += "plotter controllers:\n";
  if (plotterLines.empty()) s += "  none found\n";
  for (const std::string& l : plotterLines) s += l + "\n";

  s += "serial ports:\n";
  if (list.ports.empty()) s += "  none\n";
  for (const SerialPortInfo& p : list.ports) {
    s += "  " + p.path;
    if (p.usb) {
      s += "  usb " + Hex4(p.vid) + ":" + Hex4(p.pid);
      std::string names = Describe(p.manufacturer, p.product, p.serial);
      if (!names.empty()) s += "  " + names;
    } else if (!p.description.empty()) {
      s += "  " + p.description;
    }
    s += "\n";
  }
  if (list.legacyUartsSkipped > 0)
    s += "  (" + std::to_string(list.legacyUartsSkipped) +
         " legacy 8250 UART slots not probed; use --port /dev/ttySN to name one)\n";

  s += "usb devices:\n";
  if (list.usb.empty()) s += "  none\n";
  for (const UsbDeviceInfo& d : list.usb) {
    char head[64];
    std::snprintf(head, sizeof head, "  bus %03d device %03d  ", d.bus, d.address);
    s += head + Hex4(d.vid) + ":" + Hex4(d.pid);
    std::string names = Describe(d.manufacturer, d.product, d.serial);
    if (!names.empty()) s += "  " + names;
    s += "\n";
  }
  if (!list.usbNote.empty()) s += "  (" + list.usbNote + ")\n";
  return s;
}

}  // namespace penrelief::drivers
