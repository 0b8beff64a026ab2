// An alarm names the line that raised it: a move past the machine's travel
// (soft limit, ALARM:2) on file line N is reported as line N, not "after" the
// line before it.
#include <gtest/gtest.h>

#include <memory>

#include "drivers/gcode_job.h"
#include "drivers/plot.h"
#include "machine/profile.h"
#include "simulator/machine_config.h"
#include "simulator/simulator.h"
#include "tests/support/sim_plot.h"

namespace penrelief {
namespace {

// The default profile with homing: GRBL keeps soft limits ($20) only on a homed
// machine ($22), so that is where the device raises ALARM:2 itself.
std::string AlarmMessage(const std::string& text) {
  machine::MachineProfile m = machine::LoadMachine(machine::DefaultMachinePath());
  m.homing = true;
  drivers::GcodeJob job = drivers::ParseJob(text, "job.gcode", m);
  sim::SimConfig config = sim::ConfigFromMachine(m);
  sim::Simulator device(config);
  drivers::PlotResult r = testing::PlotOn(device, job, m);
  EXPECT_EQ(r.stream.stop, drivers::StopKind::Alarm) << r.stream.message;
  return r.stream.message;
}

TEST(AlarmLine, SoftLimitNamesTheLineThatRaisedIt) {
  std::string msg = AlarmMessage("G21 G90\nG0 X10 Y10\nG0 X9999 Y10\nG0 X0 Y0\n");
  EXPECT_NE(msg.find("ALARM:2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("raised by line 3 'G0X9999Y10'"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("after line 2"), std::string::npos) << msg;
}

TEST(AlarmLine, LaterInALongerJobToo) {
  std::string job = "G21 G90\nM5\nG4 P0.15\n";
  for (int i = 0; i < 30; ++i)
    job += "G1 X" + std::to_string(10 + i) + " Y" + std::to_string(10 + i % 3) + " F3000\n";
  job += "G1 X10 Y-400\nG1 X20 Y20\n";  // line 34
  std::string msg = AlarmMessage(job);
  EXPECT_NE(msg.find("raised by line 34 'G1X10Y-400'"), std::string::npos) << msg;
}

}  // namespace
}  // namespace penrelief
