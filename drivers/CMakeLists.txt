# drivers: the host side of the device link (transports, discovery, GRBL
# streaming, journal and resume). Uses core and the simulator, never render.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

add_library(penrelief_drivers STATIC
  backend.cc
  discovery.cc
  gcode_job.cc
  grbl_messages.cc
  grbl_protocol.cc
  grbl_streamer.cc
  journal.cc
  plot.cc
  plot_watch.cc
  device_follow.cc
  recorder_transport.cc
  serial_transport.cc
  preflight.cc
  sim_transport.cc
  termios_transport.cc)
add_library(penrelief::drivers ALIAS penrelief_drivers)
target_link_libraries(penrelief_drivers
  PUBLIC penrelief::core penrelief::simulator penrelief_warnings penrelief_sanitizers
  PRIVATE PkgConfig::LIBSERIALPORT PkgConfig::LIBUSB)
