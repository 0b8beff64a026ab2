// Huge and tiny numbers on the firmware: range checks before every integer
// conversion, GRBL's error for a value out of range, GRBL's 1 mm/min feed
// floor and its longest dwell, and the simulator's clock jumping over long
// waits (clock steps counted, never wall time).
#include <string>

#include <gtest/gtest.h>

#include "firmware_host/estimate.h"
#include "firmware_host/firmware.h"
#include "simulator/simulator.h"

namespace penrelief::fw {
namespace {

class QuietHal final : public Hal {
 public:
  double now = 0;
  std::string out;
  double NowSeconds() override { return now; }
  void AxesMoved(const double*) override {}
  void SetPen(bool, double) override {}
  void SerialWrite(const char* d, size_t n) override { out.append(d, n); }
  bool LoadSettings(Settings*) override { return false; }
  void StoreSettings(const Settings&) override {}
};

// The reply to one line sent to an idle board.
std::string Answer(const std::string& line) {
  QuietHal hal;
  Firmware fw;
  fw.Init(&hal, Settings());
  hal.out.clear();
  for (char c : line + "\n") fw.OnRxByte(static_cast<uint8_t>(c));
  fw.Poll();
  return hal.out;
}

TEST(Numbers, HugeCommandNumbersNameNoCommand) {
  EXPECT_EQ(Answer("G99999999999"), "error:20\r\n");
  EXPECT_EQ(Answer("M99999999999"), "error:20\r\n");
  EXPECT_EQ(Answer("G256"), "error:20\r\n");
  EXPECT_EQ(Answer("G" + std::string(70, '9')), "error:20\r\n");
  EXPECT_EQ(Answer("N99999999999G0"), "error:27\r\n");
}

TEST(Numbers, HugeSettingsAreInvalidStatements) {
  EXPECT_EQ(Answer("$10=99999999999"), "error:3\r\n");
  EXPECT_EQ(Answer("$99999999999=1"), "error:3\r\n");
  EXPECT_EQ(Answer("$256=1"), "error:3\r\n");
  EXPECT_EQ(Answer("$1=256"), "error:3\r\n");
  EXPECT_EQ(Answer("$10=255"), "ok\r\n");
  EXPECT_EQ(Answer("$110=99999999999"), "ok\r\n");  // a float setting: no conversion
}

TEST(Numbers, DwellPastGrblsCounterIsError38) {
  EXPECT_EQ(Answer("G4P4294967296"), "error:38\r\n");
  EXPECT_EQ(Answer("G4P3276.76"), "error:38\r\n");
  EXPECT_EQ(Answer("G4P0"), "ok\r\n");
}

TEST(Numbers, TinyFeedRunsAtGrblsFloor) {
  // GRBL's MINIMUM_FEED_RATE: 1 mm/min, so 1 mm takes a minute (plus the ramps).
  Settings s;
  const std::string job = "G1X1F0.000000001\n";
  EstimateResult r = EstimateProgram(s, job.data(), job.size());
  EXPECT_EQ(r.errorCode, 0);
  EXPECT_NEAR(r.seconds, 60.0, 0.1);
}

TEST(Numbers, SimulatorJumpsOverLongDwellsAndSlowMoves) {
  sim::SimConfig c;
  c.softLimits = false;
  sim::Simulator device(c);
  const std::string job = "G4P3000\nG1X1F0.000000001\nG4P0\n";
  device.HostWrite(reinterpret_cast<const uint8_t*>(job.data()), job.size());
  device.Advance(3100);
  sim::SimReport r = device.Report();
  EXPECT_EQ(r.okReplies, 3);
  EXPECT_NEAR(r.plotSeconds, 3060, 0.5);
  // Event to event: a handful of steps per byte and block, none per tick.
  EXPECT_LT(r.clockSteps, 400);
}

}  // namespace
}  // namespace penrelief::fw
