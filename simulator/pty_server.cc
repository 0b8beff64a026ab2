#include "simulator/pty_server.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/timer.h"

namespace penrelief::sim {
namespace {

constexpr double kNothingPending = 1e29;  // Simulator::NextEventIn when nothing is
constexpr int kEventsPerTurn = 64;        // speed 0: events between looks at the port

void SleepSeconds(double s) {
  timespec ts{static_cast<time_t>(s),
              static_cast<long>((s - static_cast<double>(static_cast<time_t>(s))) * 1e9)};
  nanosleep(&ts, nullptr);
}

// Writes all of `data` to the non-blocking master, waiting while it is full;
// false when no client holds the port any more.
bool WriteAll(int fd, const uint8_t* data, size_t n) {
  while (n > 0) {
    ssize_t w = write(fd, data, n);
    if (w > 0) {
      data += w;
      n -= static_cast<size_t>(w);
    } else if (w < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd, POLLOUT, 0};
      if (poll(&p, 1, 10) > 0 && (p.revents & (POLLHUP | POLLERR))) return false;
    } else {
      return false;
    }
  }
  return true;
}

// GRBL's real-time commands: acted on at once, never part of a line.
bool IsRealTime(uint8_t c) {
  return c == '?' || c == '!' || c == '~' || c == 0x18 || c >= 0x80;
}

int Milliseconds(double s) {
  return s <= 0 ? 0 : static_cast<int>(std::ceil(s * 1000.0));
}

}  // namespace

PtyServer::~PtyServer() {
  if (master_ >= 0) close(master_);
  if (link_.empty()) return;
  char target[256];
  const ssize_t n = readlink(link_.c_str(), target, sizeof target - 1);
  if (n > 0 && path_ == std::string(target, static_cast<size_t>(n))) unlink(link_.c_str());
}

bool PtyServer::Open(std::string* error, const std::string& link) {
  link_ = link;
  return OpenPty(error) && Link(error);
}

bool PtyServer::OpenPty(std::string* error) {
  master_ = posix_openpt(O_RDWR | O_NOCTTY);
  if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0) {
    *error = std::string("cannot create a pty: ") + std::strerror(errno);
    return false;
  }
  const char* name = ptsname(master_);
  if (name == nullptr) {
    *error = std::string("ptsname: ") + std::strerror(errno);
    return false;
  }
  path_ = name;
  // A fresh master reports no hang-up until a slave has been opened once;
  // opening and closing it here makes "no client yet" visible as POLLHUP.
  int slave = open(name, O_RDWR | O_NOCTTY);
  if (slave >= 0) close(slave);
  termios tio;
  if (tcgetattr(master_, &tio) == 0) {
    cfmakeraw(&tio);
    cfsetispeed(&tio, B115200);
    cfsetospeed(&tio, B115200);
    tcsetattr(master_, TCSANOW, &tio);
  }
  fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  return true;
}

// The link is replaced in one rename, so a sender never finds it missing.
bool PtyServer::Link(std::string* error) {
  if (link_.empty()) return true;
  const std::string tmp = link_ + ".tmp" + std::to_string(getpid());
  unlink(tmp.c_str());
  if (symlink(path_.c_str(), tmp.c_str()) != 0 || rename(tmp.c_str(), link_.c_str()) != 0) {
    *error = "cannot link " + link_ + " to " + path_ + ": " + std::strerror(errno);
    unlink(tmp.c_str());
    return false;
  }
  return true;
}

bool PtyServer::Reopen(std::string* error) {
  if (master_ >= 0) close(master_);
  master_ = -1;
  return OpenPty(error) && Link(error);
}

namespace {

// A serving session's state across the turns of Serve's loop: the client, the clock's
// hold for it (speed 0), and the wall time the clock last advanced to.
class ServeLoop {
 public:
  ServeLoop(Simulator& sim, const ServeOptions& o, LinkStats& stats, double started)
      : sim_(sim), o_(o), stats_(stats), lastWall_(started) {}

  // 1. How long (seconds) the port may keep the loop waiting; `holding` while the clock
  // waits for a client that owes bytes, until its grace runs out.
  double Wait(bool busy, bool& holding) {
    holding = false;
    if (o_.speed > 0) return busy ? std::clamp(sim_.NextEventIn() / o_.speed, 0.0, 0.002) : 0.1;
    if (!busy) return 0.1;
    if (!connected_ || quiet_ || !sim_.AwaitsHost()) return 0;
    const double now = SteadySeconds();
    if (heldSince_ < 0) {
      heldSince_ = now;
      ++stats_.holds;
    }
    const double wait = o_.graceS - (now - heldSince_);
    holding = wait > 0;
    if (holding) return wait;
    quiet_ = true;
    heldSince_ = -1;
    ++stats_.graceExpired;
    return 0;
  }

  // 2. Clients come and go: no client holds the slave while POLLHUP alone is set.
  // False when the client left and options.once ends serving.
  bool FollowClient(const pollfd& p, int ready, bool busy) {
    const bool hup = ready > 0 && (p.revents & (POLLHUP | POLLERR)) && !(p.revents & POLLIN);
    if (hup) {
      if (connected_) {
        connected_ = false;
        toHost_.clear();
        if (o_.once) return false;
      }
      if (!busy || o_.speed > 0) SleepSeconds(busy ? 0.002 : 0.01);
    } else if (!connected_) {
      // A client opened the device. A board that resets on DTR does so after
      // a bootloader pause that lets the client finish configuring the port
      // (a flush would otherwise eat the banner).
      connected_ = true;
      quiet_ = false;
      ++stats_.clients;
      if (o_.once || o_.resetOnOpen) {
        SleepSeconds(0.05);
        sim_.Reconnect();
        lastWall_ = SteadySeconds();
      }
    }
    return true;
  }

  // 3. Host to device: what the client sent, when one holds the port.
  void ReadHost(int master, const pollfd& p, int ready) {
    if (!(ready > 0 && (p.revents & POLLIN))) return;
    const ssize_t n = read(master, buf_, sizeof buf_);
    ++stats_.reads;
    if (n > 0 && connected_) {
      sim_.HostWrite(buf_, static_cast<size_t>(n));
      // Only line bytes pay what the client owes: a '?' poll does not.
      if (!std::all_of(buf_, buf_ + n, IsRealTime)) {
        quiet_ = false;
        heldSince_ = -1;
      }
    }
  }

  // 4. The machine's clock: paced by the wall, or from event to event.
  void RunClock(int master) {
    if (o_.speed > 0) {
      const double now = SteadySeconds();
      sim_.Advance((now - lastWall_) * o_.speed);
      lastWall_ = now;
      Flush(master);
      return;
    }
    // The replies gather until the machine needs the client: with lines still in its
    // receive buffer, time going on does not starve it, so the sender hears every ok
    // of a turn in one read, as from a board that is busy.
    for (int i = 0; i < kEventsPerTurn && sim_.NextEventIn() < kNothingPending; ++i) {
      if (connected_ && !quiet_ && sim_.AwaitsHost()) break;
      sim_.Step();
      Gather();
    }
    Flush(master);
  }

 private:
  // The bytes that reached the host's end of the wire.
  void Gather() {
    size_t n;
    while ((n = sim_.HostRead(buf_, sizeof buf_)) > 0)
      if (connected_) toHost_.append(reinterpret_cast<const char*>(buf_), n);
  }

  // Device to host, or nowhere without a client: a whole line in one write (a
  // sender acts on lines; a write a byte would wake it a byte), the rest once
  // nothing more is on the wire.
  void Flush(int master) {
    Gather();
    if (toHost_.empty() || (toHost_.back() != '\n' && sim_.BytesToHost() > 0)) return;
    ++stats_.writes;
    if (!WriteAll(master, reinterpret_cast<const uint8_t*>(toHost_.data()), toHost_.size()))
      connected_ = false;
    toHost_.clear();
  }

  Simulator& sim_;
  const ServeOptions& o_;
  LinkStats& stats_;
  bool connected_ = false;
  bool quiet_ = false;     // speed 0: the client let a grace pass; the clock runs until it sends
  double heldSince_ = -1;  // speed 0: when the clock began to wait for the client
  double lastWall_;
  uint8_t buf_[4096];
  std::string toHost_;  // arrived bytes of a reply line whose end is still on the wire
};

}  // namespace

// Turns of: how long to wait, poll the port, follow the client, read the host, run the
// clock (the steps of ServeLoop).
void PtyServer::Serve(Simulator& sim, const ServeOptions& o) {
  const double started = SteadySeconds(), servedBefore = stats_.servedWallS;
  ServeLoop loop(sim, o, stats_, started);
  while (!(o.stop && *o.stop)) {
    stats_.servedWallS = servedBefore + SteadySeconds() - started;
    if (o.onTurn) o.onTurn();
    const int master = master_;  // onTurn may have reopened the port
    const bool busy = sim.NextEventIn() < kNothingPending;
    bool holding = false;
    const double wait = loop.Wait(busy, holding);
    pollfd p{master, POLLIN, 0};
    const double before = SteadySeconds();
    const int ready = poll(&p, 1, Milliseconds(wait));
    const double waited = SteadySeconds() - before;
    if (!busy) stats_.idleWallS += waited;
    if (holding) stats_.heldWallS += waited;
    if (!loop.FollowClient(p, ready, busy)) break;
    loop.ReadHost(master, p, ready);
    loop.RunClock(master);
  }
  stats_.servedWallS = servedBefore + SteadySeconds() - started;
}

}  // namespace penrelief::sim
