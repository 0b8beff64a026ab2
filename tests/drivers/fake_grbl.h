// A small GRBL 1.1 look-alike on a virtual clock for the streamer's unit
// tests (the real simulator has its own tests here, sim_test.cc); unlike the
// simulator's default it reports Bf:. Serial timing, receive buffer, a planner of
// timed straight blocks, servo pen (M3 S>0 down, M5 up), status with Bf:,
// faults (error, alarm, silence, link drop) and a pen-down trace.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "drivers/transport.h"

namespace penrelief::testing {

struct FakeFaults {
  int64_t errorOnLine = -1;  // 1-based line received: answer error:errorCode, skip it
  int errorCode = 20;
  int64_t alarmOnLine = -1;  // raise ALARM:1 when this line arrives
  int64_t dropAfterLines = -1;
  bool silent = false;
};

struct Segment {
  double x0, y0, x1, y1;
};

class FakeGrbl {
 public:
  explicit FakeGrbl(int baud = 115200, int rxBytes = 128, int blocks = 15);
  void HostWrite(const uint8_t* data, size_t n);
  size_t HostRead(uint8_t* out, size_t max);
  void Advance(double seconds);
  double Now() const { return now_; }
  bool LinkUp() const { return linkUp_; }
  void Reconnect();

  FakeFaults faults;
  bool reportBf = true;
  bool losePositionOnReconnect = false;  // a board that reboots on DTR, without homing
  double feedMmS = 50;
  std::vector<Segment> trace;  // pen-down segments drawn
  int64_t linesReceived = 0, bytesLost = 0;
  double starvation = 0;  // planner empty between blocks, dwells excluded
  double firstByte = -1;
  int64_t maxRxUsed = 0;

 private:
  struct Block {
    double x0, y0, x1, y1, duration;
    bool pen;
  };
  void Step(double dt);
  void ConsumeLines();
  bool Execute(const std::string& line);  // false: cannot yet (sync)
  void Reply(const std::string& s);
  void FinishPartial();
  std::string Status() const;

  double byteTime_;
  int rxCap_, blockCap_;
  double now_ = 0;
  bool linkUp_ = true;
  std::deque<std::pair<double, uint8_t>> toDevice_, toHost_;
  std::string rx_;
  std::deque<Block> planner_;
  double blockT_ = 0;  // time into the front block
  double x_ = 0, y_ = 0;
  bool pen_ = false, spindleOn_ = false;
  bool alarm_ = false, hold_ = false;
  double dwellUntil_ = 0;
  double lastTxFree_ = 0;
  double emptySince_ = 0;
  bool hadBlock_ = false;
};

// A Transport over a FakeGrbl on its virtual clock.
std::unique_ptr<drivers::Transport> OpenFake(FakeGrbl& device);

}  // namespace penrelief::testing
