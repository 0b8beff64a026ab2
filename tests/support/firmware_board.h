// The firmware core on a bare HAL: a clock the test sets, the serial output
// kept, the axes and the pen recorded, no settings storage.
#pragma once

#include <cstddef>
#include <string>

#include "firmware_host/firmware.h"
#include "firmware_host/hal.h"

namespace penrelief::test {

class BareHal final : public fw::Hal {
 public:
  double now = 0;
  std::string out;
  double pos[3] = {0, 0, 0};
  bool pen = false;
  int penMoves = 0;
  double NowSeconds() override { return now; }
  void AxesMoved(const double mm[3]) override {
    for (int i = 0; i < 3; ++i) pos[i] = mm[i];
  }
  void SetPen(bool down, double) override {
    pen = down;
    ++penMoves;
  }
  void SerialWrite(const char* d, size_t n) override { out.append(d, n); }
  bool LoadSettings(fw::Settings*) override { return false; }
  void StoreSettings(const fw::Settings&) override {}
};

// Runs the firmware from event to event on the HAL's clock until nothing is
// left to do, for at most `maxSteps` events; returns the time it took.
inline double RunToIdle(fw::Firmware& fw, BareHal& hal, int maxSteps) {
  const double start = hal.now;
  for (int i = 0; i < maxSteps && (fw.Working() || !fw.Ready()); ++i) {
    const double dt = fw.NextEventIn();
    if (dt >= fw::Firmware::kNever) break;
    hal.now += dt;
    fw.Tick();
    fw.Poll();
  }
  return hal.now - start;
}

}  // namespace penrelief::test
