// Transport over libserialport for real serial ports (USB CDC-ACM, USB-serial
// adapters): 8N1, no flow control, DTR and RTS on (most boards reset on DTR).
#include <libserialport.h>
#include <unistd.h>

#include "core/timer.h"
#include "drivers/transport.h"

namespace penrelief::drivers {
namespace {

std::string LastSpError() {
  char* m = sp_last_error_message();
  std::string s = m ? m : "unknown error";
  sp_free_error_message(m);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

class SerialTransport : public Transport {
 public:
  SerialTransport(std::string path, sp_port* port, int baud)
      : path_(std::move(path)), port_(port), baud_(baud) {}
  ~SerialTransport() override { Close(); }

  void Write(const uint8_t* data, size_t n) override {
    CheckOpen();
    while (n > 0) {
      sp_return r = sp_blocking_write(port_, data, n, 1000);
      if (r < 0) Lost(LastSpError());
      if (r == 0 && access(path_.c_str(), F_OK) != 0) Lost("device removed");
      data += r;
      n -= static_cast<size_t>(r);
    }
  }

  size_t Read(uint8_t* out, size_t max, double deadline) override {
    CheckOpen();
    double left = deadline - SteadySeconds();
    sp_return r;
    if (left <= 0) {
      r = sp_nonblocking_read(port_, out, max);
    } else {
      // A timeout of 0 means forever to libserialport; wait at least 1 ms.
      r = sp_blocking_read_next(port_, out, max, static_cast<unsigned>(left * 1000.0) + 1);
    }
    if (r < 0) Lost(LastSpError());
    if (r == 0 && access(path_.c_str(), F_OK) != 0) Lost("device removed");
    return static_cast<size_t>(r);
  }

  void Flush() override {
    if (port_) sp_drain(port_);
  }
  void Close() override {
    if (!port_) return;
    sp_close(port_);
    sp_free_port(port_);
    port_ = nullptr;
  }
  double Now() const override { return SteadySeconds(); }
  std::string Description() const override {
    return "libserialport " + path_ + " at " + std::to_string(baud_) +
           " baud, 8N1, no flow control, DTR/RTS on";
  }

 private:
  void CheckOpen() const {
    if (!port_) throw LinkLost(path_ + ": link closed");
  }
  [[noreturn]] void Lost(const std::string& why) const {
    throw LinkLost(path_ + ": link lost (" + why + ")");
  }
  std::string path_;
  sp_port* port_;
  int baud_;
};

}  // namespace

std::unique_ptr<Transport> OpenSerialPort(const std::string& path, int baud) {
  sp_port* port = nullptr;
  if (sp_get_port_by_name(path.c_str(), &port) != SP_OK)
    ThrowData(path + ": no such serial port (" + LastSpError() + ")");
  if (sp_open(port, SP_MODE_READ_WRITE) != SP_OK) {
    std::string why = LastSpError();
    sp_free_port(port);
    ThrowData(path + ": cannot open port: " + why);
  }
  bool ok = sp_set_baudrate(port, baud) == SP_OK && sp_set_bits(port, 8) == SP_OK &&
            sp_set_parity(port, SP_PARITY_NONE) == SP_OK && sp_set_stopbits(port, 1) == SP_OK &&
            sp_set_flowcontrol(port, SP_FLOWCONTROL_NONE) == SP_OK &&
            sp_set_dtr(port, SP_DTR_ON) == SP_OK && sp_set_rts(port, SP_RTS_ON) == SP_OK;
  if (!ok) {
    std::string why = LastSpError();
    sp_close(port);
    sp_free_port(port);
    ThrowData(path + ": cannot set " + std::to_string(baud) + " baud 8N1: " + why);
  }
  sp_flush(port, SP_BUF_BOTH);
  return std::make_unique<SerialTransport>(path, port, baud);
}

}  // namespace penrelief::drivers
