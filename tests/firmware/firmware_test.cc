// The firmware core on a bare test HAL: GRBL protocol, parser errors, real-time
// commands, alarms, settings, and the planner against analytic profiles.
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "firmware_host/estimate.h"
#include "firmware_host/firmware.h"
#include "tests/support/firmware_board.h"

namespace penrelief::fw {
namespace {

class Board {
 public:
  explicit Board(const Settings& s = Settings()) { fw.Init(&hal, s); }
  // Sends bytes through the receive path and polls.
  void Send(const std::string& bytes) {
    for (char c : bytes) fw.OnRxByte(static_cast<uint8_t>(c));
    fw.Poll();
  }
  // The output since the last call.
  std::string Take() {
    std::string s = hal.out;
    hal.out.clear();
    return s;
  }
  // Runs the machine in steps of `dt` for `seconds`.
  void Run(double seconds, double dt = 0.001) {
    for (double t = 0; t < seconds; t += dt) {
      hal.now += dt;
      fw.Tick();
      fw.Poll();
    }
  }
  // Runs until nothing is left to do; returns the time it took.
  double RunToIdle() { return test::RunToIdle(fw, hal, 1000000); }
  test::BareHal hal;
  Firmware fw;
};

Settings DefaultEstimate() {
  Settings s;  // 80/80/400 steps/mm, 9000/9000/1000 mm/min, 1000/1000/500 mm/s^2, 0.01, 0.12 s, 16
  return s;
}

TEST(Protocol, BannerAndStatusReport) {
  Board b;
  EXPECT_EQ(b.Take(), "\r\nGrbl 1.1h ['$' for help]\r\n");
  b.Send("?");
  // GRBL's first report after a reset carries WCO:, the next Ov:.
  EXPECT_EQ(b.Take(), "<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n");
  b.Send("$10=3\n");
  b.Send("?");
  EXPECT_EQ(b.Take(), "ok\r\n<Idle|MPos:0.000,0.000,0.000|Bf:15,128|FS:0,0|Ov:100,100,100>\r\n");
}

TEST(Protocol, EveryConstructTheToolpathEmits) {
  Board b;
  b.Take();
  const char* lines[] = {"G21 G90",
                         "(page 1 of 1)",
                         "; a comment",
                         "N10 G0 X10 Y20",
                         "M3 S1000",
                         "G4 P0.15",
                         "G1 X20 Y20 F3000",
                         "g1 x20.5 y21",
                         "G1 X30 (mid) Y25",
                         "M5",
                         "G91 G0 X-5",
                         "G90",
                         "G92 X0 Y0",
                         "G0 X1 Y1",
                         "G20 G0 X0.1",
                         "G21",
                         "G17 G94 G54",
                         "M3 S500",
                         "M5 ; lift",
                         "",
                         "M2"};
  for (const char* l : lines) {
    b.Send(std::string(l) + "\n");
    b.RunToIdle();
    std::string reply = b.Take();
    EXPECT_NE(reply.find("ok\r\n"), std::string::npos) << l << " -> " << reply;
    EXPECT_EQ(reply.find("error"), std::string::npos) << l << " -> " << reply;
  }
  // G92 made (25, 25) the work origin; G20 X0.1 is 2.54 mm, on whole steps.
  EXPECT_NEAR(b.hal.pos[0], 25.0 + 2.54, 0.5 / 80);
  EXPECT_NEAR(b.hal.pos[1], 26.0, 1e-9);
  EXPECT_FALSE(b.fw.PenDown());
}

TEST(Protocol, MalformedLinesAnswerGrblErrorsAndMoveNothing) {
  struct Case {
    std::string line;
    int error;
  };
  const Case cases[] = {
      {"G1 X10 Q5 F100", 20},  // unknown word
      {"G1 X F100", 2},        // missing value
      {"G1 X1.2.3 F100", 1},   // the number ends at the second '.', which is no letter
      {"1 X10", 1},            // no command letter
      {"G0 G1 X10", 24},       // two motion words: GRBL's axis-command check comes first
      {"G20 G21", 21},
      {"G4 P1 G92 X0", 21},  // two non-modal words
      {"G1 X10", 22},        // no feed rate yet
      {"G4", 28},            // dwell without P
      {"X1 X2", 25},         // word repeated
      {"G5 X1", 20},
      {"G1.5 X1", 23},  // a G-code with a mantissa
      {"M7", 20},
      {"G92", 26},
      {"G0 X1 P2", 36},  // P without G4
      {"F-100", 4},
      {"$999=1", 3},
      {"$100=abc", 2},
      {"G1 X10 Y10 F1000 " + std::string(80, '0'), 11},  // past 79 characters
  };
  for (const Case& c : cases) {
    Board b;
    b.Take();
    b.Send(c.line + "\n");
    b.Run(0.5);
    EXPECT_EQ(b.Take(), "error:" + std::to_string(c.error) + "\r\n") << c.line;
    EXPECT_EQ(b.hal.pos[0], 0.0) << c.line;
    EXPECT_EQ(b.hal.pos[1], 0.0) << c.line;
    EXPECT_FALSE(b.fw.Working()) << c.line;
  }
}

TEST(Protocol, ReceiveBufferLosesAndCountsOverflow) {
  Board b;
  for (int i = 0; i < 200; ++i) b.fw.OnRxByte('X');
  EXPECT_EQ(b.fw.Counters().bytesLost, 72);
  EXPECT_EQ(b.fw.RxBytesUsed(), 128);
}

TEST(Protocol, FeedHoldAndCycleStart) {
  Board b;
  b.Send("G1 X100 F3000\n");
  b.Run(0.5);
  b.Take();
  b.Send("!");
  b.Run(0.01);
  b.Send("?");
  EXPECT_EQ(b.Take().rfind("<Hold:1", 0), 0u);
  b.Run(0.2);
  b.Send("?");
  EXPECT_EQ(b.Take().rfind("<Hold:0", 0), 0u);
  double held = b.hal.pos[0];
  b.Run(1.0);
  EXPECT_EQ(b.hal.pos[0], held);
  b.Send("~");
  b.RunToIdle();
  EXPECT_NEAR(b.hal.pos[0], 100, 1e-9);
}

TEST(Protocol, SoftResetDuringMotionAlarmsAndLocks) {
  Board b;
  b.Send("G1 X100 F3000\n");
  b.Run(0.3);
  b.Take();
  b.Send("\x18");
  EXPECT_EQ(b.Take(), "ALARM:3\r\n\r\nGrbl 1.1h ['$' for help]\r\n[MSG:'$H'|'$X' to unlock]\r\n");
  double stopped = b.hal.pos[0];
  b.Run(0.5);
  EXPECT_EQ(b.hal.pos[0], stopped);
  b.Send("G0 X0\n");
  EXPECT_EQ(b.Take(), "error:9\r\n");
  b.Send("$X\n");
  EXPECT_EQ(b.Take(), "[MSG:Caution: Unlocked]\r\nok\r\n");
  b.Send("G0 X0\n");
  EXPECT_EQ(b.Take(), "ok\r\n");
}

TEST(Protocol, SoftLimitRaisesAlarm2) {
  Settings s;
  s.homing = s.softLimits = true;  // GRBL takes $20=1 only with $22=1
  Board b(s);
  b.Send("$X\n");
  b.Take();
  b.Send("G0 X300\n");
  b.Run(0.1);
  EXPECT_EQ(b.Take(), "ALARM:2\r\n[MSG:Reset to continue]\r\n");
  EXPECT_EQ(b.hal.pos[0], 0.0);
  b.Send("?");
  EXPECT_EQ(b.Take().rfind("<Alarm", 0), 0u);
  b.Send("G0 X1\n");
  EXPECT_EQ(b.Take(), "");  // nothing but reset and status until reset
  // The reset ends the alarmed line's wait: GRBL answers its ok, then reboots.
  b.Send("\x18");
  EXPECT_EQ(b.Take(), "ok\r\n\r\nGrbl 1.1h ['$' for help]\r\n[MSG:'$H'|'$X' to unlock]\r\n");
}

TEST(Protocol, SettingsViewAndChange) {
  Board b;
  b.Take();
  b.Send("$$\n");
  std::string all = b.Take();
  EXPECT_NE(all.find("$11=0.010\r\n"), std::string::npos);
  EXPECT_NE(all.find("$100=80.000\r\n"), std::string::npos);
  EXPECT_NE(all.find("$132=10.000\r\n"), std::string::npos);
  EXPECT_EQ(all.substr(all.size() - 4), "ok\r\n");
  b.Send("$100=100\n$120=250.5\n$20=1\n$22=1\n$20=1\n$H\n");
  b.RunToIdle();
  EXPECT_EQ(b.Take(), "ok\r\nok\r\nerror:10\r\nok\r\nok\r\nok\r\n");
  EXPECT_EQ(b.fw.CurrentSettings().stepsPerMm[0], 100);
  EXPECT_EQ(b.fw.CurrentSettings().accelMmS2[0], 250.5);
  b.Send("$I\n$G\n");
  EXPECT_NE(b.Take().find("[GC:G0 G54 G17 G21 G90 G94 M5 M9 T0 F0 S0]"), std::string::npos);
}

TEST(Protocol, HomingOnlyWhereEnabled) {
  Board plain;
  plain.Take();
  plain.Send("$H\n");
  EXPECT_EQ(plain.Take(), "error:5\r\n");
  Settings s;
  s.homing = true;
  Board homed(s);
  EXPECT_NE(homed.Take().find("[MSG:'$H'|'$X' to unlock]"), std::string::npos);
  homed.Send("G0 X1\n$H\n");
  homed.RunToIdle();
  EXPECT_EQ(homed.Take(), "error:9\r\nok\r\n");
  homed.Send("G0 X1\n");
  homed.RunToIdle();
  EXPECT_EQ(homed.Take(), "ok\r\n");
}

TEST(Protocol, PenWaitsForMotionNotItsTravel) {
  Board b;
  b.Send("G1 X10 F600\nM3 S1000\n");
  EXPECT_EQ(b.Take(), "\r\nGrbl 1.1h ['$' for help]\r\nok\r\n");
  double t = b.RunToIdle();
  EXPECT_EQ(b.Take(), "ok\r\n");
  EXPECT_TRUE(b.hal.pen);
  // 10 mm at 10 mm/s from rest to rest, then GRBL's $1 stop delay (25 ms);
  // the servo's travel is the job's own G4, as on GRBL.
  EXPECT_NEAR(t, 1.0 + 10.0 / 1000.0 + 0.025, 1e-9);
}

TEST(Planner, LongMoveMatchesAnalyticTrapezoid) {
  Settings s = DefaultEstimate();
  const char* job = "G1 X200 F3000\n";
  EstimateResult r = EstimateProgram(s, job, std::strlen(job));
  const double stop = 0.025;  // GRBL's $1 stop delay once the planner runs dry
  double v = 50, a = 1000, analytic = 200 / v + v / a + stop;
  EXPECT_LT(std::fabs(r.seconds - analytic) / analytic, 1e-3);
  EXPECT_NEAR(r.seconds, analytic, 1e-9);
  // A rapid diagonal: y limits the rate and the acceleration.
  s.maxRateMmMin[1] = 1200;
  s.accelMmS2[1] = 200;
  const char* rapid = "G0 X100 Y100\n";
  r = EstimateProgram(s, rapid, std::strlen(rapid));
  double len = 100 * std::sqrt(2.0), rate = 20 * std::sqrt(2.0), acc = 200 * std::sqrt(2.0);
  analytic = len / rate + rate / acc + stop;
  EXPECT_NEAR(r.seconds, analytic, 1e-9);
  // Too short to reach the rate: a triangle.
  const char* shortMove = "G1 X1 F6000\n";
  r = EstimateProgram(DefaultEstimate(), shortMove, std::strlen(shortMove));
  EXPECT_NEAR(r.seconds, 2 * std::sqrt(1.0 / 1000.0) + stop, 1e-9);
  RecordProperty("trapezoid_seconds", std::to_string(r.seconds));
}

TEST(Planner, SquareCornersSlowToJunctionSpeed) {
  Board b;
  b.Send("G1 X50 F6000\nG1 Y50\nG1 X0\nG1 Y0\n");
  // GRBL's formula for a 90 degree corner: the junction unit vector is
  // diagonal, so its acceleration is 1000 / cos 45.
  double sinHalf = std::sqrt(0.5), accel = 1000 / std::sqrt(0.5);
  double expected = std::sqrt(accel * 0.01 * sinHalf / (1 - sinHalf));
  for (int corner = 0; corner < 3; ++corner) {
    double dt = b.fw.NextEventIn();
    b.hal.now += dt;
    b.fw.Tick();
    EXPECT_NEAR(b.fw.SpeedMmS(), expected, 1e-9 * expected) << corner;
  }
  RecordProperty("junction_mm_s", std::to_string(expected));
  // Straight on, a junction does not slow.
  Board line;
  line.Send("G1 X50 F6000\nG1 X100\n");
  line.hal.now += line.fw.NextEventIn();
  line.fw.Tick();
  EXPECT_NEAR(line.fw.SpeedMmS(), 100, 1e-9);
}

TEST(Planner, LookAheadMatchesAcrossPlannerSizes) {
  // Many collinear short segments: a deeper ring reaches a higher speed.
  std::string job = "G1 F9000\n";
  for (int i = 1; i <= 200; ++i) job += "G1 X" + std::to_string(i * 0.5) + "\n";
  Settings s = DefaultEstimate();
  s.plannerBlocks = 4;
  double shallow = EstimateProgram(s, job.data(), job.size()).seconds;
  s.plannerBlocks = 16;
  double deep = EstimateProgram(s, job.data(), job.size()).seconds;
  EXPECT_LT(deep, shallow);
  // 100 mm as one move.
  const char* one = "G1 X100 F9000\n";
  double single = EstimateProgram(s, one, std::strlen(one)).seconds;
  EXPECT_GE(deep, single - 1e-9);
  EXPECT_LT(deep, single * 1.25);
}

TEST(Estimate, CountsPenAndErrors) {
  const char* job =
      "G21 G90\nG0 X10 Y10\nM3 S1000\nG4 P0.15\nG1 X20 Y10 F3000\nM5\nG4 P0.15\n"
      "G0 X0 Y0\nM3 S1000\nG1 X0 Y5\nM5\nG1 X1 Q1\nM2\n";
  EstimateResult r = EstimateProgram(DefaultEstimate(), job, std::strlen(job));
  EXPECT_NEAR(r.penDownMm, 15, 1e-9);
  EXPECT_NEAR(r.penUpMm, std::hypot(10, 10) + std::hypot(20, 10), 1e-9);
  EXPECT_EQ(r.penLifts, 2);
  EXPECT_EQ(r.lines, 13);
  EXPECT_EQ(r.errorLine, 12);
  EXPECT_EQ(r.errorCode, 20);
  // Z pen: down at z <= 0.
  const char* zjob = "G0 Z5\nG0 X10\nG1 Z0 F1000\nG1 X20 F3000\nG1 Z5 F1000\nM2\n";
  Settings zs = DefaultEstimate();
  zs.zPen = true;
  EstimateResult z = EstimateProgram(zs, zjob, std::strlen(zjob));
  EXPECT_NEAR(z.penDownMm, 10, 1e-9);
  EXPECT_NEAR(z.penUpMm, 10, 1e-9);
  EXPECT_EQ(z.penLifts, 1);
}

TEST(Estimate, HundredThousandLinesQuickly) {
  std::string job = "G21 G90\nG1 F3000\n";
  for (int i = 0; i < 100000; ++i) {
    double a = i * 0.01;
    job += "G1 X" + std::to_string(100 + 50 * std::cos(a)) + " Y" +
           std::to_string(100 + 50 * std::sin(a)) + "\n";
  }
  auto start = std::chrono::steady_clock::now();
  EstimateResult r = EstimateProgram(DefaultEstimate(), job.data(), job.size());
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.lines, 100002);
  EXPECT_EQ(r.errorCode, 0);
  EXPECT_GT(r.seconds, 0);
  RecordProperty("estimate_100k_wall_s", std::to_string(wall));
  std::printf("EstimateProgram: 100002 lines in %.3f s (plot %.1f s)\n", wall, r.seconds);
}

}  // namespace
}  // namespace penrelief::fw
