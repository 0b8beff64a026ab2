// The simulator behind a pseudo-terminal, so any serial sender can talk to it
// (Klipper's src/linux console and grblHAL's Simulator do the same): the
// master side is in raw mode and the device path is the slave's name. By
// default it is a powered plotter: clients come and go, and the firmware's
// state, position and paper stay as they are.
#pragma once

#include <csignal>
#include <functional>
#include <string>

#include "simulator/simulator.h"

namespace penrelief::sim {

struct ServeOptions {
  // Virtual seconds per wall second; 0: as fast as the link allows, from
  // event to event, the clock held while a client owes the machine its bytes.
  double speed = 1.0;
  // End when the first client closes the port (its opening resets the board).
  bool once = false;
  // A client's opening resets the board, as the DTR line resets most
  // Arduino-based GRBL boards.
  bool resetOnOpen = false;
  // With speed 0: how long (wall seconds) the clock waits for a client that
  // owes bytes before it goes on without them.
  double graceS = 0.25;
  const volatile std::sig_atomic_t* stop = nullptr;  // non-zero ends Serve
  // Called on the serving thread every turn of its loop (at least every 0.1 s
  // of wall time): reports on request, fault injection.
  std::function<void()> onTurn;
};

// What the link did, in wall seconds (the machine's own time is the report's).
struct LinkStats {
  int64_t clients = 0;       // openings of the port
  double idleWallS = 0;      // the machine had nothing to do and waited for a client
  double heldWallS = 0;      // the clock was held for a client that owed bytes (speed 0)
  int64_t holds = 0;         // ... how many times: round trips the link had to make
  int64_t graceExpired = 0;  // ... and went on without them
  int64_t writes = 0;        // writes to the port: one a reply line (noise: what came before quiet)
  int64_t reads = 0;         // reads from the port
  double servedWallS = 0;    // in Serve
};

class PtyServer {
 public:
  PtyServer() = default;
  ~PtyServer();
  PtyServer(const PtyServer&) = delete;
  PtyServer& operator=(const PtyServer&) = delete;

  // Creates the pty (posix_openpt, grantpt, unlockpt, raw mode); false with
  // a message on failure. With `link`, a symbolic link at that path names
  // the device (made atomically, and moved when the pty is reopened).
  bool Open(std::string* error, const std::string& link = "");
  // The slave's path, e.g. /dev/pts/7.
  const std::string& DevicePath() const { return path_; }
  // Serves `sim` until *options.stop becomes non-zero (or, with once, its
  // client closes the port).
  void Serve(Simulator& sim, const ServeOptions& options);
  // From the serving thread (onTurn): the device side closes the port, so
  // the client sees its link go, and opens a new one (a cable pulled and
  // plugged back in); the machine runs on. False with a message on failure.
  bool Reopen(std::string* error);
  const LinkStats& Stats() const { return stats_; }

 private:
  bool OpenPty(std::string* error);
  bool Link(std::string* error);
  int master_ = -1;
  std::string path_, link_;
  LinkStats stats_;
};

}  // namespace penrelief::sim
