#include "tests/drivers/fake_grbl.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace penrelief::testing {
namespace {

// A decimal number as GRBL reads it (strtod would take "0X10" as hex).
double Num(const char* p) {
  std::string n;
  if (*p == '-' || *p == '+') n.push_back(*p++);
  while (std::isdigit(static_cast<unsigned char>(*p)) || *p == '.') n.push_back(*p++);
  return std::strtod(n.c_str(), nullptr);
}

}  // namespace

FakeGrbl::FakeGrbl(int baud, int rxBytes, int blocks)
    : byteTime_(baud > 0 ? 10.0 / baud : 0.0), rxCap_(rxBytes), blockCap_(blocks) {
  Reply("\r\nGrbl 1.1h ['$' for help]\r\n");
}

void FakeGrbl::Reply(const std::string& s) {
  if (faults.silent) return;
  double t = std::max(now_, lastTxFree_);
  for (char c : s) {
    t += byteTime_;
    toHost_.push_back({t, static_cast<uint8_t>(c)});
  }
  lastTxFree_ = t;
}

void FakeGrbl::HostWrite(const uint8_t* data, size_t n) {
  if (!linkUp_) return;
  if (firstByte < 0) firstByte = now_;
  double t = toDevice_.empty() ? now_ : std::max(now_, toDevice_.back().first);
  for (size_t i = 0; i < n; ++i) {
    t += byteTime_;
    toDevice_.push_back({t, data[i]});
  }
}

size_t FakeGrbl::HostRead(uint8_t* out, size_t max) {
  if (!linkUp_ || faults.silent) return 0;
  size_t k = 0;
  while (k < max && !toHost_.empty() && toHost_.front().first <= now_) {
    out[k++] = toHost_.front().second;
    toHost_.pop_front();
  }
  return k;
}

std::string FakeGrbl::Status() const {
  char buf[128];
  const char* state = alarm_ ? "Alarm" : hold_ ? "Hold:0" : planner_.empty() ? "Idle" : "Run";
  double x = x_, y = y_;
  if (!planner_.empty()) {
    const Block& b = planner_.front();
    double f = b.duration > 0 ? std::min(1.0, blockT_ / b.duration) : 1.0;
    x = b.x0 + f * (b.x1 - b.x0), y = b.y0 + f * (b.y1 - b.y0);
  }
  if (reportBf)
    std::snprintf(buf, sizeof buf, "<%s|MPos:%.3f,%.3f,0.000|Bf:%d,%d|FS:0,0>\r\n", state, x, y,
                  blockCap_ - static_cast<int>(planner_.size()),
                  rxCap_ - static_cast<int>(rx_.size()));
  else
    std::snprintf(buf, sizeof buf, "<%s|MPos:%.3f,%.3f,0.000|FS:0,0>\r\n", state, x, y);
  return buf;
}

void FakeGrbl::FinishPartial() {
  if (planner_.empty()) return;
  const Block& b = planner_.front();
  double f = b.duration > 0 ? std::min(1.0, blockT_ / b.duration) : 1.0;
  double x = b.x0 + f * (b.x1 - b.x0), y = b.y0 + f * (b.y1 - b.y0);
  if (b.pen && f > 0) trace.push_back({b.x0, b.y0, x, y});
  x_ = x, y_ = y;
  planner_.clear();
  blockT_ = 0;
}

void FakeGrbl::Reconnect() {
  bool moving = !planner_.empty();
  FinishPartial();
  linkUp_ = true;
  toDevice_.clear();
  toHost_.clear();
  rx_.clear();
  lastTxFree_ = now_;
  hold_ = false;
  pen_ = spindleOn_ = false;
  if (losePositionOnReconnect) x_ = y_ = 0;
  Reply("\r\nGrbl 1.1h ['$' for help]\r\n");
  hadBlock_ = false;
  if (moving) {
    alarm_ = true;
    Reply("ALARM:3\r\n");
  }
}

bool FakeGrbl::Execute(const std::string& raw) {
  std::string line;
  for (char c : raw)
    if (c != ' ' && c != '\r') line.push_back(static_cast<char>(std::toupper(c)));
  if (line == "$X") {
    alarm_ = false;
    Reply("[MSG:Caution: Unlocked]\r\nok\r\n");
    return true;
  }
  if (alarm_) {
    Reply("error:9\r\n");
    return true;
  }
  bool sync = line.find('M') != std::string::npos || line.rfind("G4", 0) == 0;
  if (sync && (!planner_.empty() || now_ < dwellUntil_)) return false;
  if (!sync && planner_.size() >= static_cast<size_t>(blockCap_)) return false;
  double tx = x_, ty = y_;
  if (!planner_.empty()) tx = planner_.back().x1, ty = planner_.back().y1;
  double nx = tx, ny = ty;
  bool rapid = false, move = false;
  for (size_t i = 0; i < line.size(); ++i) {
    char c = line[i];
    if (!std::isalpha(static_cast<unsigned char>(c))) continue;
    double v = Num(line.c_str() + i + 1);
    if (c == 'G' && v == 0) rapid = true;
    if (c == 'G' && v == 4) {
      size_t p = line.find('P');
      dwellUntil_ = now_ + (p == std::string::npos ? 0 : Num(line.c_str() + p + 1));
    }
    if (c == 'M' && (v == 3 || v == 4)) {
      size_t s = line.find('S');
      spindleOn_ = true;
      pen_ = s != std::string::npos && Num(line.c_str() + s + 1) > 0;
    }
    if (c == 'M' && v == 5) spindleOn_ = pen_ = false;
    if (c == 'X') nx = v, move = true;
    if (c == 'Y') ny = v, move = true;
  }
  if (move && (nx != tx || ny != ty)) {
    if (planner_.empty() && hadBlock_) {
      double gapStart = std::max(emptySince_, dwellUntil_);
      if (now_ > gapStart) starvation += now_ - gapStart;
    }
    hadBlock_ = true;
    double len = std::hypot(nx - tx, ny - ty);
    planner_.push_back({tx, ty, nx, ny, len / (rapid ? 3 * feedMmS : feedMmS), pen_});
  }
  Reply("ok\r\n");
  return true;
}

void FakeGrbl::ConsumeLines() {
  for (;;) {
    size_t nl = rx_.find('\n');
    if (nl == std::string::npos) return;
    std::string line = rx_.substr(0, nl);
    if (!linkUp_) return;
    int64_t number = linesReceived + 1;
    if (number == faults.errorOnLine) {
      rx_.erase(0, nl + 1);
      ++linesReceived;
      Reply("error:" + std::to_string(faults.errorCode) + "\r\n");
      continue;
    }
    if (number == faults.alarmOnLine && !alarm_) {
      FinishPartial();
      alarm_ = true;
      Reply("ALARM:1\r\n");
    }
    if (!Execute(line)) return;
    rx_.erase(0, nl + 1);
    ++linesReceived;
    if (linesReceived == faults.dropAfterLines) linkUp_ = false;
  }
}

void FakeGrbl::Step(double dt) {
  double end = now_ + dt;
  while (!toDevice_.empty() && toDevice_.front().first <= end) {
    uint8_t c = toDevice_.front().second;
    toDevice_.pop_front();
    if (c == '?') {
      Reply(Status());
    } else if (c == '!') {
      hold_ = true;
    } else if (c == '~') {
      hold_ = false;
    } else if (c == 0x18) {
      Reconnect();
    } else if (c >= 0x80) {
    } else if (rx_.size() >= static_cast<size_t>(rxCap_)) {
      ++bytesLost;
    } else {
      rx_.push_back(static_cast<char>(c));
      maxRxUsed = std::max<int64_t>(maxRxUsed, static_cast<int64_t>(rx_.size()));
    }
  }
  // Motion.
  double t = dt;
  while (t > 0 && !planner_.empty() && !hold_ && !alarm_) {
    Block& b = planner_.front();
    double left = b.duration - blockT_;
    if (left > t) {
      blockT_ += t;
      t = 0;
      break;
    }
    t -= left;
    if (b.pen) trace.push_back({b.x0, b.y0, b.x1, b.y1});
    x_ = b.x1, y_ = b.y1;
    planner_.pop_front();
    blockT_ = 0;
    if (planner_.empty()) emptySince_ = end - t;
  }
  now_ = end;
  ConsumeLines();
}

void FakeGrbl::Advance(double seconds) {
  while (seconds > 1e-12) {
    double dt = std::min(seconds, 0.0002);
    Step(dt);
    seconds -= dt;
  }
}

namespace {

class FakeTransport : public drivers::Transport {
 public:
  explicit FakeTransport(FakeGrbl& d) : d_(d) {}
  void Write(const uint8_t* data, size_t n) override {
    if (!d_.LinkUp()) throw drivers::LinkLost("fake: link lost");
    d_.HostWrite(data, n);
  }
  size_t Read(uint8_t* out, size_t max, double deadline) override {
    for (;;) {
      if (!d_.LinkUp()) throw drivers::LinkLost("fake: link lost");
      size_t n = d_.HostRead(out, max);
      if (n > 0) return n;
      if (d_.Now() >= deadline - 1e-9) return 0;
      d_.Advance(std::min(0.0005, deadline - d_.Now()));
    }
  }
  void Flush() override {}
  void Close() override {}
  double Now() const override { return d_.Now(); }
  std::string Description() const override { return "fake GRBL"; }

 private:
  FakeGrbl& d_;
};

}  // namespace

std::unique_ptr<drivers::Transport> OpenFake(FakeGrbl& device) {
  return std::make_unique<FakeTransport>(device);
}

}  // namespace penrelief::testing
