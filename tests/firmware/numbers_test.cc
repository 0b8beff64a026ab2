// Huge and tiny numbers on the firmware: range checks before every integer
// conversion, GRBL's error for a value out of range, GRBL's 1 mm/min feed
// floor and its longest dwell, and the simulator's clock jumping over long
// waits (clock steps counted, never wall time).
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "firmware_host/estimate.h"
#include "firmware_host/firmware.h"
#include "simulator/simulator.h"
#include "tests/support/firmware_board.h"
#include "tests/support/test_util.h"

namespace penrelief::fw {
namespace {

// The reply to one line sent to an idle board.
std::string Answer(const std::string& line) {
  test::BareHal hal;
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
  // Found by fuzz_firmware_line (corpus: found_command_number_negative).
  EXPECT_EQ(Answer("G-1020000000000"), "error:20\r\n");
  EXPECT_EQ(Answer("M-3"), "error:20\r\n");
}

TEST(Numbers, HugeSettingsAreInvalidStatements) {
  EXPECT_EQ(Answer("$10=99999999999"), "error:3\r\n");
  EXPECT_EQ(Answer("$99999999999=1"), "error:3\r\n");
  EXPECT_EQ(Answer("$256=1"), "error:3\r\n");
  // Found by fuzz_gcode_job (corpus: found_setting_index_negative.gcode).
  EXPECT_EQ(Answer("$-99999999999=1"), "error:3\r\n");
  EXPECT_EQ(Answer("$-1=1"), "error:3\r\n");
  EXPECT_EQ(Answer("$1=256"), "error:3\r\n");
  EXPECT_EQ(Answer("$10=255"), "ok\r\n");
  EXPECT_EQ(Answer("$110=99999999999"), "ok\r\n");  // a float setting: no conversion
}

TEST(Numbers, DwellPastGrblsCounterIsError38) {
  EXPECT_EQ(Answer("G4P4294967296"), "error:38\r\n");
  EXPECT_EQ(Answer("G4P3276.76"), "error:38\r\n");
  EXPECT_EQ(Answer("G4P0"), "ok\r\n");
}

TEST(Numbers, EightSignificantDigitsAsGrblReadsThem) {
  // read_float keeps 8 digits, leading zeros counted: F0.000000001 is F0.
  EXPECT_EQ(Answer("G1X1F0.000000001"), "error:22\r\n");
  EXPECT_EQ(Answer("G1X1F0.0000001"), "ok\r\n");
}

TEST(Numbers, TinyFeedRunsAtGrblsFloor) {
  // GRBL's MINIMUM_FEED_RATE: 1 mm/min, so 1 mm takes a minute (plus the ramps).
  Settings s;
  const std::string job = "G1X1F0.0001\n";
  EstimateResult r = EstimateProgram(s, job.data(), job.size());
  EXPECT_EQ(r.errorCode, 0);
  EXPECT_NEAR(r.seconds, 60.0 + 0.025, 0.01);  // and GRBL's $1 stop delay
}

TEST(Numbers, SimulatorJumpsOverLongDwellsAndSlowMoves) {
  sim::SimConfig c;
  c.firmware.softLimits = false;
  sim::Simulator device(c);
  const std::string job = "G4P3000\nG1X1F0.0001\nG4P0\n";
  device.HostWrite(reinterpret_cast<const uint8_t*>(job.data()), job.size());
  device.Advance(3100);
  sim::SimReport r = device.Report();
  EXPECT_EQ(r.okReplies, 3);
  EXPECT_NEAR(r.plotSeconds, 3060.025, 0.01);
  // Event to event: a handful of steps per byte and block, none per tick.
  EXPECT_LT(r.clockSteps, 400);
}

// What a board answers to `text`, fed line by line as a host tool feeds it
// (Firmware::FeedLine), each line run to idle before the next.
std::string Replies(const std::string& text) {
  test::BareHal hal;
  Firmware fw;
  fw.Init(&hal, Settings());
  hal.out.clear();
  auto runToIdle = [&] {
    for (int i = 0; i < 1000 && (fw.Working() || !fw.Ready()); ++i) {
      const double dt = fw.NextEventIn();
      if (dt >= Firmware::kNever) break;
      hal.now += dt;
      fw.Tick();
      fw.Poll();
    }
  };
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    runToIdle();
    fw.FeedLine(text.data() + start, end - start);
    fw.FeedLine("\n", 1);
    fw.Poll();
    runToIdle();
    start = end + 1;
  }
  return hal.out;
}

TEST(Numbers, AxisOfZeroStepsPerMmStaysPutAndReportsANumber) {
  // GRBL takes $100=0 and then divides by it; the model keeps X still.
  const std::string out = Replies("$100=0\nG0X10Y5\n?\n");
  EXPECT_EQ(out.rfind("ok\r\nok\r\n<Idle|MPos:0.000,5.000,0.000|", 0), 0u) << out;
}

TEST(Numbers, FuzzFindingOfZeroStepsReportsNumbers) {
  // The fuzz input ($100= with a byte GRBL drops, so 0, then two status
  // reports) once cast a NaN position to an integer.
  const std::string out = Replies(ReadFile(
      test::SourcePath("tests/fuzz/corpus/fuzz_firmware_line/found_zero_steps_per_mm_status")));
  EXPECT_NE(out.find("ok\r\nok\r\n<Idle|MPos:0.000,0.000,0.000|"), std::string::npos) << out;
  EXPECT_EQ(out.find("922337"), std::string::npos) << out;  // a NaN cast to uint64
}

TEST(Numbers, MoveOfMoreStepsThanALongHoldsIsAMove) {
  // 10^35 mm on X and Y: the step counts once summed past a long's range
  // (fuzz corpus: found_steps_past_long, UBSan's signed overflow) and wrapped
  // to 0 steps, so the move was dropped as empty.
  const std::string huge(35, '9');
  const std::string out = Replies("G0X" + huge + "Y" + huge + "\n?\n");
  EXPECT_EQ(out.rfind("ok\r\n<Run|", 0), 0u) << out;
  const std::string fuzz = Replies(
      ReadFile(test::SourcePath("tests/fuzz/corpus/fuzz_firmware_line/found_steps_past_long")));
  EXPECT_EQ(fuzz.find("922337"), std::string::npos) << fuzz;
}

TEST(Numbers, EstimateStopsAtItsHorizon) {
  // An arc of radius 4e35 mm in 65,535 segments of 4e31 mm (found by
  // fuzz_gcode_job: found_arc_radius_huge.gcode) once ran for minutes on a
  // clock 1e34 s out, too coarse to end a block; it stops at 1e8 s now.
  const std::string job =
      ReadFile(test::SourcePath("tests/fuzz/corpus/fuzz_gcode_job/found_arc_radius_huge.gcode"));
  EstimateResult r = EstimateProgram(Settings(), job.data(), job.size());
  EXPECT_TRUE(r.pastHorizon);
  EXPECT_EQ(r.horizonLine, 10);  // fed while the arc (line 9) ran
  EXPECT_LE(r.seconds, kEstimateHorizonS);
  EXPECT_LT(r.clockSteps, 100);
}

TEST(Numbers, EstimateOfDaysOfVirtualTimeTakesAFewStepsPerBlock) {
  // F1 and a 73 m move: 4.4e6 s, then a block whose last nanometre took less
  // than one ulp of the clock, so the estimate stepped by nothing for ever.
  const std::string job = ReadFile(
      test::SourcePath("tests/fuzz/corpus/fuzz_gcode_job/found_estimate_below_clock_ulp.gcode"));
  EstimateResult r = EstimateProgram(Settings(), job.data(), job.size());
  EXPECT_EQ(r.errorCode, 0);
  EXPECT_GT(r.seconds, 8.7e6);
  EXPECT_LT(r.clockSteps, 8 * r.lines);
  // The short repro of the brief: three lines, a handful of steps.
  const std::string shortJob = "G21 G90\nG1 X10 Y0 F1\nG1 X258.147 Y73000\n";
  r = EstimateProgram(Settings(), shortJob.data(), shortJob.size());
  EXPECT_NEAR(r.seconds, 60 * (10 + std::hypot(248.147, 73000.0)), 1.0);
  EXPECT_LT(r.clockSteps, 20);
}

}  // namespace
}  // namespace penrelief::fw
