// Picks the Transport backend for a port path.
#include <libserialport.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "drivers/transport.h"

namespace penrelief::drivers {

BackendChoice ChooseBackend(const std::string& port) {
  if (port.rfind("record:", 0) == 0) {
    std::string file = port.substr(7);
    if (file.empty()) ThrowUsage("--port record:FILE needs a file name");
    return {Backend::Recorder, file, "record: prefix: dry run into a file"};
  }
  struct stat st {};
  if (stat(port.c_str(), &st) != 0)
    ThrowData(port + ": no such port (" + std::strerror(errno) + ")");
  if (!S_ISCHR(st.st_mode)) ThrowData(port + ": not a serial port (not a character device)");
  sp_port* p = nullptr;
  if (sp_get_port_by_name(port.c_str(), &p) == SP_OK) {
    sp_free_port(p);
    return {Backend::SerialPort, port, "libserialport knows the port"};
  }
  return {Backend::Termios, port,
          "libserialport does not know the port (no sysfs entry, e.g. a pty): termios fd"};
}

std::unique_ptr<Transport> OpenPort(const BackendChoice& choice, int baud) {
  switch (choice.backend) {
    case Backend::SerialPort:
      return OpenSerialPort(choice.path, baud);
    case Backend::Termios:
      return OpenTermios(choice.path, baud);
    case Backend::Recorder:
      return OpenRecorder(choice.path);
  }
  ThrowUsage(choice.path + ": unknown backend");
}

}  // namespace penrelief::drivers
