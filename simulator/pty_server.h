// The simulator behind a pseudo-terminal, so any serial sender can talk to it
// (Klipper's src/linux console and grblHAL's Simulator do the same): the
// master side is in raw mode and the device path is the slave's name.
#pragma once

#include <csignal>
#include <string>

#include "simulator/simulator.h"

namespace penrelief::sim {

class PtyServer {
 public:
  PtyServer() = default;
  ~PtyServer();
  PtyServer(const PtyServer&) = delete;
  PtyServer& operator=(const PtyServer&) = delete;

  // Creates the pty (posix_openpt, grantpt, unlockpt, raw mode); false with
  // a message on failure.
  bool Open(std::string* error);
  // The slave's path, e.g. /dev/pts/7.
  const std::string& DevicePath() const { return path_; }
  // Serves `sim` until a client that had the device open closes it (EOF) or
  // *stop becomes non-zero; the client's opening resets the board (banner).
  // Virtual time runs at wall time times `speed`;
  // speed <= 0 runs it as fast as the machine allows while there is work.
  void Serve(Simulator& sim, double speed, const volatile std::sig_atomic_t* stop);

 private:
  int master_ = -1;
  std::string path_;
};

}  // namespace penrelief::sim
