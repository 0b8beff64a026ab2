#include "simulator/pty_server.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "core/timer.h"

namespace penrelief::sim {
namespace {

void SleepSeconds(double s) {
  timespec ts{static_cast<time_t>(s),
              static_cast<long>((s - static_cast<double>(static_cast<time_t>(s))) * 1e9)};
  nanosleep(&ts, nullptr);
}

// Writes all of `data` to the non-blocking master, waiting while it is full.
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

}  // namespace

PtyServer::~PtyServer() {
  if (master_ >= 0) close(master_);
}

bool PtyServer::Open(std::string* error) {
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

void PtyServer::Serve(Simulator& sim, double speed, const volatile std::sig_atomic_t* stop) {
  bool connected = false;
  double last = SteadySeconds();
  uint8_t buf[4096];
  while (!(stop && *stop)) {
    pollfd p{master_, POLLIN, 0};
    int ready = poll(&p, 1, 2);
    if (ready > 0 && (p.revents & (POLLHUP | POLLERR)) && !(p.revents & POLLIN)) {
      // No client has the slave open: before the first one, wait for it.
      if (connected) break;
      SleepSeconds(0.01);
      last = SteadySeconds();
      continue;
    }
    if (!connected) {
      // A client opened the device: the board resets as a USB-serial board
      // does on DTR, after a bootloader pause that lets the client finish
      // configuring the port (a flush would otherwise eat the banner).
      connected = true;
      SleepSeconds(0.05);
      sim.Reconnect();
      last = SteadySeconds();
    }
    if (ready > 0 && (p.revents & POLLIN)) {
      ssize_t n = read(master_, buf, sizeof buf);
      if (n > 0) sim.HostWrite(buf, static_cast<size_t>(n));
      if (n < 0 && errno == EIO) break;
    }
    double now = SteadySeconds();
    double elapsed = now - last;
    last = now;
    sim.Advance(speed > 0 ? elapsed * speed : 0.05);
    size_t n;
    while ((n = sim.HostRead(buf, sizeof buf)) > 0) {
      if (!WriteAll(master_, buf, n)) return;
    }
  }
}

}  // namespace penrelief::sim
