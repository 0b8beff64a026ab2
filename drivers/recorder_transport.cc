// Dry-run sink: records the G-code lines a job streams (realtime one-byte
// commands such as '?' are answered but not recorded) and answers like an
// infinitely fast GRBL device, on a clock that jumps to each read's deadline.
#include <deque>

#include "core/atomic_file.h"
#include "drivers/transport.h"

namespace penrelief::drivers {
namespace {

const char kBanner[] = "\r\nGrbl 1.1h ['$' for help]\r\n";

class RecorderTransport : public Transport {
 public:
  explicit RecorderTransport(std::string path) : path_(std::move(path)) { Queue(kBanner); }
  ~RecorderTransport() override {
    try {
      Close();
    } catch (const Error&) {
    }
  }

  void Write(const uint8_t* data, size_t n) override {
    if (closed_) throw LinkLost(path_ + ": recorder closed");
    for (size_t i = 0; i < n; ++i) {
      uint8_t c = data[i];
      if (c == '?') {
        Queue("<Idle|MPos:0.000,0.000,0.000|FS:0,0>\r\n");
      } else if (c == 0x18) {
        Queue(kBanner);
      } else if (c == '!' || c == '~' || c >= 0x80) {
        continue;
      } else {
        record_.push_back(static_cast<char>(c));
        if (c == '\n') Queue("ok\r\n");
      }
    }
  }

  size_t Read(uint8_t* out, size_t max, double deadline) override {
    if (closed_) throw LinkLost(path_ + ": recorder closed");
    if (replies_.empty()) {
      if (deadline > now_) now_ = deadline;
      return 0;
    }
    size_t n = 0;
    while (n < max && !replies_.empty()) {
      out[n++] = replies_.front();
      replies_.pop_front();
    }
    return n;
  }

  void Flush() override {}
  void Close() override {
    if (closed_) return;
    closed_ = true;
    WriteFileAtomic(path_, record_);
  }
  double Now() const override { return now_; }
  std::string Description() const override {
    return "record to " + path_ + " (dry run; an ideal GRBL answers)";
  }

 private:
  void Queue(const char* s) {
    for (; *s; ++s) replies_.push_back(static_cast<uint8_t>(*s));
  }
  std::string path_;
  std::string record_;
  std::deque<uint8_t> replies_;
  double now_ = 0;
  bool closed_ = false;
};

}  // namespace

std::unique_ptr<Transport> OpenRecorder(const std::string& path) {
  CheckOutputPath(path, "recording");
  return std::make_unique<RecorderTransport>(path);
}

}  // namespace penrelief::drivers
