// Transport over a POSIX tty file descriptor (ptys and ttys libserialport
// refuses): raw mode, 8N1, poll() for reads with a deadline on the wall clock.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/timer.h"
#include "drivers/transport.h"

namespace penrelief::drivers {
namespace {

speed_t SpeedFor(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    default:
      return B0;
  }
}

class TermiosTransport : public Transport {
 public:
  TermiosTransport(std::string path, int fd, int baud)
      : path_(std::move(path)), fd_(fd), baud_(baud) {}
  ~TermiosTransport() override { Close(); }

  void Write(const uint8_t* data, size_t n) override {
    while (n > 0) {
      CheckOpen();
      ssize_t w = ::write(fd_, data, n);
      if (w < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN) {
          pollfd p{fd_, POLLOUT, 0};
          int r = poll(&p, 1, 1000);
          if (r > 0 && (p.revents & (POLLHUP | POLLERR))) Lost("hung up");
          continue;
        }
        Lost(std::strerror(errno));
      }
      data += w;
      n -= static_cast<size_t>(w);
    }
  }

  size_t Read(uint8_t* out, size_t max, double deadline) override {
    for (;;) {
      CheckOpen();
      double left = deadline - SteadySeconds();
      int ms = left <= 0 ? 0 : static_cast<int>(left * 1000.0 + 0.999);
      pollfd p{fd_, POLLIN, 0};
      int r = poll(&p, 1, ms);
      if (r < 0) {
        if (errno == EINTR) return 0;
        Lost(std::strerror(errno));
      }
      if (r == 0) return 0;
      if (p.revents & POLLIN) {
        ssize_t n = ::read(fd_, out, max);
        if (n > 0) return static_cast<size_t>(n);
        if (n == 0) Lost("end of file");
        if (errno == EAGAIN || errno == EINTR) continue;
        Lost(std::strerror(errno));
      }
      if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) Lost("hung up");
    }
  }

  void Flush() override {
    if (fd_ >= 0) tcdrain(fd_);
  }
  void Close() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  double Now() const override { return SteadySeconds(); }
  std::string Description() const override {
    return "termios " + path_ + " at " + std::to_string(baud_) + " baud, 8N1, raw";
  }

 private:
  void CheckOpen() const {
    if (fd_ < 0) throw LinkLost(path_ + ": link closed");
  }
  [[noreturn]] void Lost(const std::string& why) const {
    throw LinkLost(path_ + ": link lost (" + why + ")");
  }
  std::string path_;
  int fd_;
  int baud_;
};

}  // namespace

std::unique_ptr<Transport> OpenTermios(const std::string& path, int baud) {
  speed_t speed = SpeedFor(baud);
  if (speed == B0) ThrowUsage(path + ": unsupported baud rate " + std::to_string(baud));
  int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) ThrowData(path + ": cannot open port: " + std::strerror(errno));
  if (!isatty(fd)) {
    ::close(fd);
    ThrowData(path + ": not a serial port or terminal");
  }
  termios t{};
  if (tcgetattr(fd, &t) != 0) {
    int err = errno;
    ::close(fd);
    ThrowData(path + ": cannot read port settings: " + std::strerror(err));
  }
  cfmakeraw(&t);
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  t.c_cflag |= CLOCAL | CREAD | CS8;
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  cfsetispeed(&t, speed);
  cfsetospeed(&t, speed);
  if (tcsetattr(fd, TCSANOW, &t) != 0) {
    int err = errno;
    ::close(fd);
    ThrowData(path + ": cannot set port to " + std::to_string(baud) +
              " 8N1: " + std::strerror(err));
  }
  return std::make_unique<TermiosTransport>(path, fd, baud);
}

}  // namespace penrelief::drivers
