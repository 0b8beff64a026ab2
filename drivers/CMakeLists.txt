# drivers: the host side of the device link (transports, discovery, GRBL
# streaming, journal and resume). Uses the machine and the simulator (the
# in-process link), never render.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

penrelief_add_library(drivers
  SOURCES backend.cc discovery.cc gcode_job.cc grbl_messages.cc grbl_protocol.cc grbl_streamer.cc
          journal.cc plot.cc preflight.cc recorder_transport.cc serial_transport.cc
          sim_transport.cc termios_transport.cc
  PUBLIC penrelief::core penrelief::machine penrelief::simulator
  PRIVATE PkgConfig::LIBSERIALPORT PkgConfig::LIBUSB)
