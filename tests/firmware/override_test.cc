// GRBL's real-time overrides act on the planned blocks, as
// plan_update_velocity_profile_parameters does: the machine's speed follows
// within an acceleration ramp and the status report's FS: and Ov: say so.
#include <string>

#include <gtest/gtest.h>

#include "simulator/simulator.h"

namespace penrelief::sim {
namespace {

std::string Say(Simulator& sim, const std::string& bytes, double seconds) {
  sim.HostWrite(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  sim.Advance(seconds);
  std::string out;
  uint8_t buf[512];
  size_t n;
  while ((n = sim.HostRead(buf, sizeof buf)) > 0) out.append(reinterpret_cast<char*>(buf), n);
  return out;
}

TEST(Overrides, FeedAndRapidOverridesChangeTheSpeed) {
  Simulator sim{SimConfig()};
  Say(sim, "??", 0.1);  // GRBL's first two reports carry WCO: and Ov:
  EXPECT_EQ(Say(sim, "G1X150F1000\n", 2.0), "ok\r\n");
  EXPECT_NE(Say(sim, "?", 0.01).find("|FS:1000,0"), std::string::npos);
  // +10 % twice: the feed rises to 1200 mm/min, and Ov: comes at once.
  Say(sim, "\x91\x91", 0.5);
  std::string s = Say(sim, "?", 0.01);
  EXPECT_NE(s.find("<Run|"), std::string::npos) << s;
  EXPECT_NE(s.find("|FS:1200,0|Ov:120,100,100>"), std::string::npos) << s;
  // Down to the 10 % floor.
  Say(sim, std::string(20, '\x92'), 0.5);
  s = Say(sim, "?", 0.01);
  EXPECT_NE(s.find("|FS:100,0|"), std::string::npos) << s;
  Say(sim, "\x90", 20);
  // Rapids at 25 %: 9000 mm/min becomes 2250.
  Say(sim, "\x97G0X0\n", 1.0);
  s = Say(sim, "?", 0.01);
  EXPECT_NE(s.find("|FS:2250,0"), std::string::npos) << s;
}

}  // namespace
}  // namespace penrelief::sim
