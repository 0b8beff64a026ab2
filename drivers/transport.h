// The host side of the device link: one byte-stream interface under the GRBL
// streamer, with a backend per kind of link (real serial port, pty or other
// tty, the in-process simulator, a record-to-file sink for dry runs).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "core/error.h"

namespace penrelief::sim {
class Simulator;
}

namespace penrelief::drivers {

// The link went away (cable pulled, device reset, pty closed): a data Error
// the streamer turns into a stop that `--resume` can continue from.
class LinkLost : public Error {
 public:
  explicit LinkLost(const std::string& message) : Error(ErrorKind::Data, message) {}
};

class Transport {
 public:
  virtual ~Transport() = default;
  // Sends all `n` bytes; throws LinkLost when the link is gone.
  virtual void Write(const uint8_t* data, size_t n) = 0;
  // Copies up to `max` bytes that arrive before `deadline` (Now()'s clock) into
  // `out`; returns 0 when none came by then. Throws LinkLost.
  virtual size_t Read(uint8_t* out, size_t max, double deadline) = 0;
  // Waits until the bytes written so far have left the host.
  virtual void Flush() = 0;
  // Releases the link; later calls throw LinkLost.
  virtual void Close() = 0;
  // Seconds on this link's clock: wall time for real links, the simulator's
  // virtual time for the in-process backend (its Read advances that clock).
  virtual double Now() const = 0;
  // One line for --verbose: backend, path and settings.
  virtual std::string Description() const = 0;
  // Seconds of Now()'s clock from now in which the device surely sends
  // nothing unasked and nothing it was sent is waiting: known only to an
  // unpaced in-process simulator (its next event), so the streamer polls at
  // events, not at 5 Hz of virtual time. 0 for every real link.
  virtual double QuietFor() const { return 0; }

  void Write(const std::string& s) { Write(reinterpret_cast<const uint8_t*>(s.data()), s.size()); }
};

// Serial port through libserialport at `baud`, 8N1, no flow control, DTR and
// RTS asserted. Throws a data Error naming the port when it cannot be opened.
std::unique_ptr<Transport> OpenSerialPort(const std::string& path, int baud);
// Any tty (ptys included, which libserialport 0.1 cannot open) through a POSIX
// termios file descriptor: raw mode, 8N1, `baud`.
std::unique_ptr<Transport> OpenTermios(const std::string& path, int baud);
// The in-process simulator on virtual time; `device` must outlive the transport.
// Read advances the simulator's clock from event to event until a reply line
// arrives; with `realTimeFactor` > 0 it paces virtual time to wall time (1: real
// time, 0: as fast as possible) in waits of at most `stepSeconds` of wall time.
std::unique_ptr<Transport> OpenSimulator(sim::Simulator& device, double stepSeconds = 0.0005,
                                         double realTimeFactor = 0.0);
// A dry run: every byte written goes to `path` (written atomically at Close),
// and an ideal GRBL device answers at once (banner, ok per line, Idle status).
std::unique_ptr<Transport> OpenRecorder(const std::string& path);

// Which backend OpenPort picks for a path, and why (said under --verbose).
enum class Backend { SerialPort, Termios, Recorder };
struct BackendChoice {
  Backend backend;
  std::string path;    // the device or file path
  std::string reason;  // one line
};
// "record:FILE" is the recorder; a path that libserialport knows (it has a
// sysfs entry: ttyUSB, ttyACM, ...) is libserialport; any other existing
// character device (ptys) is termios. A missing path is a data Error.
BackendChoice ChooseBackend(const std::string& port);
std::unique_ptr<Transport> OpenPort(const BackendChoice& choice, int baud);

}  // namespace penrelief::drivers
