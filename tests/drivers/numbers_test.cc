// Numbers out of GRBL's ranges are refused by the job parser, naming the line
// and GRBL's answer; long dwells and slow moves stream through the simulator
// in a few clock steps per status poll.
#include <gtest/gtest.h>

#include <functional>

#include "core/error.h"
#include "drivers/gcode_job.h"
#include "drivers/plot.h"
#include "drivers/transport.h"
#include "machine/profile.h"
#include "simulator/machine_config.h"
#include "simulator/simulator.h"
#include "tests/support/errors.h"
#include "tests/support/jobs.h"
#include "tests/support/sim_plot.h"

namespace penrelief {
namespace {

// The refusal's message, or "" for a job that is accepted.
std::string ErrorOf(const std::function<void()>& f) {
  return test::RefusalOf(f, false).message;
}
using testing::Servo;

TEST(JobNumbers, OutOfRangeWordsAreRefusedWithGrblsAnswer) {
  auto err = [](const std::string& text) {
    return ErrorOf([&] { drivers::ParseJob(text, "j", Servo()); });
  };
  // The job parser is the firmware's own (fw::ParseGcodeLine): it refuses what
  // GRBL would answer with an error, and names the answer.
  EXPECT_EQ(err("G0X1\nG99999999999\n"),
            "j:2: GRBL answers error:20 (unsupported or invalid g-code command found in block) "
            "to \"G99999999999\"");
  EXPECT_NE(err("M99999999999\n").find("j:1: GRBL answers error:20"), std::string::npos);
  EXPECT_NE(err("G-1020000000000\n").find("j:1: GRBL answers error:20"), std::string::npos);
  // An arc of radius 4e35 mm: refused, not estimated for minutes.
  EXPECT_EQ(err("G21G90\nG1X10Y10F3000\nG2X90Y80I444444444444444444444444444444444440\n"),
            "j:3: the job's plot time passes 1e8 s (three years) by this line: a move or arc "
            "that long is not a drawing");
  EXPECT_NE(err("N99999999999G0X1\n").find("error:27"), std::string::npos);
  EXPECT_NE(err("G4P4294967296\n").find("error:38"), std::string::npos);
  EXPECT_NE(err("$10=99999999999\n").find("j:1: GRBL answers error:3"), std::string::npos);
  EXPECT_NE(err("$99999999999=1\n").find("error:3"), std::string::npos);
  EXPECT_NE(err("$50=1\n").find("error:3"), std::string::npos);  // no such setting
  EXPECT_NE(err("$0=2\n").find("error:6"), std::string::npos);   // step pulse under 3 us
  EXPECT_EQ(err("$110=99999\nG4P3276.75\nG1X1F0.0000001\n"), "");
  // GRBL reads 8 significant digits, leading zeros counted: this F is 0.
  EXPECT_NE(err("G1X1F0.000000001\n").find("error:22"), std::string::npos);
  // What only the firmware's parser knows: modal groups, unused words, arcs.
  EXPECT_NE(err("G0G1X1\n").find("error:24"), std::string::npos);
  EXPECT_NE(err("G1X1F100P2\n").find("error:36"), std::string::npos);
  EXPECT_NE(err("G2X10I4F100\n").find("error:33"), std::string::npos);
}

TEST(JobNumbers, LongDwellAndSlowMoveStreamInFewClockSteps) {
  machine::MachineProfile m = Servo();
  drivers::GcodeJob job = drivers::ParseJob("G21G90\nG4P3000\nG1X1F0.0001\nG0X0\n", "slow", m);
  sim::Simulator device(sim::ConfigFromMachine(m));
  drivers::PlotResult r = testing::PlotOn(device, job, m);
  EXPECT_EQ(r.stream.stop, drivers::StopKind::Finished) << r.stream.message;
  sim::SimReport rep = device.Report();
  EXPECT_GT(rep.plotSeconds, 3060);
  // The streamer polls '?' five times a second: a few steps per poll, not one
  // per half millisecond as a fixed-step clock would take (over 6 million).
  EXPECT_LT(rep.clockSteps, 20 * rep.plotSeconds / 0.2);
}

}  // namespace
}  // namespace penrelief
