// Unit tests: job validation, GRBL replies and messages, journal, discovery
// formatting, backend choice, the recorder.
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/error.h"
#include "drivers/discovery.h"
#include "drivers/gcode_job.h"
#include "drivers/grbl_messages.h"
#include "drivers/grbl_protocol.h"
#include "drivers/grbl_streamer.h"
#include "drivers/journal.h"
#include "drivers/plot.h"
#include "drivers/transport.h"
#include "machine/profile.h"
#include "tests/support/errors.h"
#include "tests/support/jobs.h"

namespace penrelief {
namespace {

using testing::Scratch;

// The refusal's message, or "" for a job that is accepted.
std::string ErrorOf(const std::function<void()>& f) {
  return test::RefusalOf(f, false).message;
}
using testing::Servo;

TEST(GcodeJob, StripsCommentsAndTracksState) {
  drivers::GcodeJob job =
      drivers::ParseJob("(header)\nG21 G90 ; units\n\nG0 X10 Y20\nM3 S1000\nG1 X13 Y24 F1500\nM5\n",
                        "job.gcode", Servo());
  ASSERT_EQ(job.lines.size(), 5u);
  EXPECT_EQ(job.lines[0].text, "G21G90");
  EXPECT_EQ(job.lines[0].fileLine, 2);
  EXPECT_TRUE(job.lines[1].makesBlock);
  EXPECT_EQ(job.lines[1].after.motion, 0);
  EXPECT_TRUE(job.lines[2].isPen);
  EXPECT_TRUE(job.lines[2].after.penDown);
  EXPECT_DOUBLE_EQ(job.lines[3].penDownMm, 5.0);
  EXPECT_DOUBLE_EQ(job.lines[3].after.feedMmMin, 1500);
  EXPECT_FALSE(job.lines[4].after.penDown);
  EXPECT_EQ(job.lines[4].after.penLine, 4);
  EXPECT_DOUBLE_EQ(job.penDownMm, 5.0);
}

TEST(GcodeJob, InchesAndRelative) {
  drivers::GcodeJob job = drivers::ParseJob("G20\nG91\nG1 X1 Y0 F10\nG1 X1\n", "j", Servo());
  EXPECT_NEAR(job.lines[3].after.x, 50.8, 1e-9);
  EXPECT_NEAR(job.lines[3].after.feedMmMin, 254, 1e-9);
  EXPECT_TRUE(job.lines[3].after.relative);
}

// The job is read by the firmware's own parser: offsets, arcs, program end
// and the pen rule are the firmware's.
TEST(GcodeJob, FollowsTheFirmwaresParser) {
  drivers::GcodeJob job = drivers::ParseJob(
      "G21G90\nG10L2P1X10Y5\nG0X0Y0\nM3S1000\nG2X10Y0I5J0F600\nG3X0Y0R5\nG92X1\nG1X2\nM2\n", "j",
      Servo());
  ASSERT_EQ(job.lines.size(), 9u);
  EXPECT_DOUBLE_EQ(job.lines[2].after.x, 0.0);  // work coordinates, G54 at (10, 5)
  EXPECT_DOUBLE_EQ(job.lines[4].after.x, 10.0);
  EXPECT_NEAR(job.lines[4].penDownMm, 5 * std::acos(-1.0), 1e-9);  // a half circle, clockwise
  EXPECT_NEAR(job.lines[5].penDownMm, 5 * std::acos(-1.0), 1e-9);  // back by R, the short way
  EXPECT_DOUBLE_EQ(job.lines[6].after.x, 1.0);                     // G92 makes here X1
  EXPECT_DOUBLE_EQ(job.lines[7].after.x, 2.0);
  EXPECT_DOUBLE_EQ(job.lines[7].penDownMm, 1.0);
  EXPECT_TRUE(job.lines[8].isPen);  // M2 stops the spindle: the pen lifts
  EXPECT_FALSE(job.lines[8].after.penDown);
  EXPECT_EQ(job.lines[8].after.motion, 1);  // and the motion mode is G1 again
  EXPECT_TRUE(job.lines[4].makesBlock);
  EXPECT_FALSE(job.lines[6].makesBlock);
}

TEST(GcodeJob, RejectsWhatIsNotGcode) {
  EXPECT_EQ(ErrorOf([] { drivers::ParseJob("G0 X1\nhello world\n", "j.gcode", Servo()); }),
            "j.gcode:2: not G-code: \"hello world\"");
  EXPECT_EQ(
      ErrorOf([] { drivers::ParseJob(std::string("G0 X1\nG1\0X2\n", 12), "j.gcode", Servo()); }),
      "j.gcode:2: not G-code: binary byte 0x00");
  EXPECT_EQ(ErrorOf([] { drivers::ParseJob("\x89PNG\r\n", "j.png", Servo()); }),
            "j.png:1: not G-code: binary byte 0x89");
  EXPECT_EQ(ErrorOf([] { drivers::ParseJob("; nothing\n\n", "e.gcode", Servo()); }),
            "e.gcode: no G-code lines in the job");
  EXPECT_NE(ErrorOf([] {
              drivers::ParseJob("G1 X" + std::string(90, '1') + "\n", "l", Servo());
            }).find("l:1: line is 93 characters"),
            std::string::npos);
  EXPECT_EQ(ErrorOf([] { drivers::ParseJob("G1 X\n", "j", Servo()); }),
            "j:1: not G-code: \"G1 X\"");
  EXPECT_EQ(ErrorOf([] { drivers::ParseJob("G1 (open\n", "j", Servo()); }),
            "j:1: not G-code: unclosed comment in \"G1 (open\"");
}

TEST(GcodeJob, AcceptsSystemCommandsAndPercent) {
  drivers::GcodeJob job = drivers::ParseJob("%\n$X\n$H\nG0X1\n%\n", "j", Servo());
  ASSERT_EQ(job.lines.size(), 3u);
  EXPECT_EQ(job.lines[0].text, "$X");
}

TEST(GrblProtocol, ParsesReplies) {
  drivers::GrblReply s = drivers::ParseReply("<Run|MPos:1.500,-2.250,0.000|Bf:14,100|FS:3000,0>");
  ASSERT_EQ(s.kind, drivers::ReplyKind::Status);
  EXPECT_EQ(s.status.state, "Run");
  EXPECT_DOUBLE_EQ(s.status.mpos[0], 1.5);
  EXPECT_DOUBLE_EQ(s.status.mpos[1], -2.25);
  EXPECT_EQ(s.status.blocksFree, 14);
  EXPECT_EQ(s.status.bytesFree, 100);
  drivers::GrblReply w = drivers::ParseReply("<Hold:0|WPos:1,2,3|WCO:10,20,30>");
  EXPECT_EQ(w.status.state, "Hold:0");
  EXPECT_DOUBLE_EQ(w.status.mpos[1], 22);
  EXPECT_EQ(drivers::ParseReply("ok").kind, drivers::ReplyKind::Ok);
  EXPECT_EQ(drivers::ParseReply("error:22").code, 22);
  EXPECT_EQ(drivers::ParseReply("ALARM:3").kind, drivers::ReplyKind::Alarm);
  EXPECT_EQ(drivers::ParseReply("Grbl 1.1h ['$' for help]").kind, drivers::ReplyKind::Banner);
  EXPECT_EQ(drivers::ParseReply("[MSG:'$H'|'$X' to unlock]").kind, drivers::ReplyKind::Message);
}

TEST(GrblMessages, KnowsErrorsAndAlarms) {
  EXPECT_EQ(drivers::GrblErrorMeaning(20), "unsupported or invalid g-code command found in block");
  EXPECT_EQ(drivers::GrblErrorMeaning(22), "feed rate has not yet been set or is undefined");
  EXPECT_NE(drivers::GrblAlarmMeaning(1).find("hard limit"), std::string::npos);
  EXPECT_EQ(drivers::GrblErrorMeaning(99), "unknown error code");
  for (int c = 1; c <= 38; ++c)
    if (c < 18 || c > 19) {
      EXPECT_NE(drivers::GrblErrorMeaning(c), "unknown error code") << c;
    }
  for (int c = 1; c <= 9; ++c) EXPECT_NE(drivers::GrblAlarmMeaning(c), "unknown alarm code") << c;
}

TEST(Journal, RoundTripsAndRefusesDamage) {
  Scratch dir;
  std::string p = dir.File("job.gcode.journal");
  EXPECT_FALSE(drivers::ReadJournal(p).has_value());
  drivers::WriteJournal(p, {0xdeadbeefcafef00dull, 100, 42, 40, 45});
  std::optional<drivers::JournalRecord> r = drivers::ReadJournal(p);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->jobHash, 0xdeadbeefcafef00dull);
  EXPECT_EQ(r->jobLines, 100);
  EXPECT_EQ(r->acked, 42);
  EXPECT_EQ(r->done, 40);
  EXPECT_EQ(r->sent, 45);
  EXPECT_EQ(r->alarm, 0);
  drivers::WriteJournal(p, {7, 100, 42, 40, 45, 3, 57});  // stopped by ALARM:3 in line 57
  EXPECT_EQ(drivers::ReadJournal(p)->alarm, 3);
  EXPECT_EQ(drivers::ReadJournal(p)->alarmLine, 57);
  EXPECT_EQ(drivers::ReadJournal(p)->written, 0);
  drivers::WriteJournal(p, {7, 100, 42, 40, 45, 0, 0, false, 44});  // 44 lines written before it
  EXPECT_EQ(drivers::ReadJournal(p)->written, 44);
  dir.Write("job.gcode.journal",
            "penrelief-journal 1\njob 0000000000000007 100\nacked 42\ndone 40\nsent 45\n"
            "written 46\n");  // more written than sent
  EXPECT_EQ(ErrorOf([&] { drivers::ReadJournal(p); }), p + ": damaged job journal");
  dir.Write("job.gcode.journal", "garbage");
  EXPECT_EQ(ErrorOf([&] { drivers::ReadJournal(p); }), p + ": damaged job journal");
}

TEST(Discovery, KnownControllers) {
  EXPECT_NE(drivers::KnownController(0x1a86, 0x7523).find("CH340"), std::string::npos);
  EXPECT_NE(drivers::KnownController(0x0403, 0x6001).find("FTDI"), std::string::npos);
  EXPECT_NE(drivers::KnownController(0x0403, 0x6015).find("FTDI"), std::string::npos);
  EXPECT_EQ(drivers::KnownController(0x2341, 0x0043), "Arduino");
  EXPECT_EQ(drivers::KnownController(0x2341, 0x8036), "Arduino");
  EXPECT_NE(drivers::KnownController(0x0483, 0x5740).find("STM32"), std::string::npos);
  EXPECT_NE(drivers::KnownController(0x04d8, 0xfd92).find("EiBotBoard"), std::string::npos);
  EXPECT_EQ(drivers::KnownController(0x046d, 0xc52b), "");
}

TEST(Discovery, MapsUsbDevicesToTheirPorts) {
  drivers::PortList list;
  drivers::SerialPortInfo p;
  p.path = "/dev/ttyUSB0";
  p.usb = true;
  p.vid = 0x1a86, p.pid = 0x7523, p.bus = 1, p.address = 4;
  list.ports.push_back(p);
  drivers::UsbDeviceInfo d;
  d.bus = 1, d.address = 4, d.vid = 0x1a86, d.pid = 0x7523;
  d.product = "USB Serial";
  list.usb.push_back(d);
  drivers::UsbDeviceInfo mouse;
  mouse.bus = 1, mouse.address = 2, mouse.vid = 0x046d, mouse.pid = 0xc52b;
  list.usb.push_back(mouse);
  list.legacyUartsSkipped = 4;
  std::string s = drivers::FormatPortList(list);
  EXPECT_NE(s.find("1a86:7523 CH340 USB-serial (GRBL boards, Arduino clones) (USB Serial): "
                   "/dev/ttyUSB0"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("bus 001 device 002  046d:c52b"), std::string::npos) << s;
  EXPECT_NE(s.find("4 legacy 8250 UART slots not probed"), std::string::npos) << s;
}

TEST(Discovery, SaysSoWhenThereIsNothing) {
  std::string s = drivers::FormatPortList(drivers::PortList{});
  EXPECT_NE(s.find("plotter controllers:\n  none found\n"), std::string::npos) << s;
  EXPECT_NE(s.find("serial ports:\n  none\n"), std::string::npos) << s;
  EXPECT_NE(s.find("usb devices:\n  none\n"), std::string::npos) << s;
}

TEST(Discovery, ListsWithoutOpeningLegacyUarts) {
  drivers::PortList list;
  drivers::ListSerialPorts(list);
  drivers::ListUsbDevices(list);
  for (const drivers::SerialPortInfo& p : list.ports)
    EXPECT_EQ(p.path.find("/dev/ttyS"), std::string::npos);
  EXPECT_FALSE(drivers::FormatPortList(list).empty());
}

TEST(Backend, ChoosesByPath) {
  Scratch dir;
  EXPECT_EQ(ErrorOf([] { drivers::ChooseBackend("/dev/ttyUSB-none-such"); }),
            "/dev/ttyUSB-none-such: no such port (No such file or directory)");
  std::string file = dir.Write("plain.txt", "x");
  EXPECT_EQ(ErrorOf([&] { drivers::ChooseBackend(file); }),
            file + ": not a serial port (not a character device)");
  EXPECT_EQ(drivers::ChooseBackend("record:" + dir.File("r.gcode")).backend,
            drivers::Backend::Recorder);
  int master = -1, slave = -1;
  char name[128];
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  drivers::BackendChoice c = drivers::ChooseBackend(name);
  EXPECT_EQ(c.backend, drivers::Backend::Termios) << c.reason;
  std::unique_ptr<drivers::Transport> t = drivers::OpenPort(c, 115200);
  EXPECT_NE(t->Description().find("termios"), std::string::npos);
  close(master);
  close(slave);
}

TEST(Recorder, DryRunRecordsTheStreamedLines) {
  Scratch dir;
  machine::MachineProfile m = Servo();
  drivers::GcodeJob job = drivers::ParseJob(testing::MakeJob(3, 5), "job.gcode", m);
  std::string rec = dir.File("dry.gcode");
  {
    std::unique_ptr<drivers::Transport> t = drivers::OpenRecorder(rec);
    drivers::PlotOptions opt;
    opt.machine = m;
    drivers::PlotResult r = drivers::PlotJob(*t, job, opt);
    EXPECT_EQ(r.stream.stop, drivers::StopKind::Finished) << r.stream.message;
    EXPECT_EQ(r.jobAcked, static_cast<int64_t>(job.lines.size()));
    t->Close();
  }
  std::string expected;
  for (const drivers::JobLine& l : job.lines) expected += l.text + "\n";
  std::ifstream f(rec);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), expected);
}

}  // namespace
}  // namespace penrelief
