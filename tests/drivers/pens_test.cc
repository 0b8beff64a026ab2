// Pen changes on the plotter: `plot` through a real pty waits at the M0 of a
// pen change until told, the simulator's paper shows each pen's colour, a
// crash in the second pen's part resumes with that pen without redrawing the
// first, --pen plots one part, and pre-flight refuses a job with pens on a
// profile without them before a byte is sent.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>

#include "core/atomic_file.h"
#include "core/color.h"
#include "core/png_io.h"
#include "core/timer.h"
#include "drivers/gcode_job.h"
#include "drivers/journal.h"
#include "drivers/plot.h"
#include "drivers/transport.h"
#include "machine/profile.h"
#include "simulator/machine_config.h"
#include "simulator/outputs.h"
#include "simulator/simulator.h"
#include "tests/support/drawings.h"
#include "tests/support/jobs.h"
#include "tests/support/served.h"
#include "toolpath/svg_input.h"
#include "toolpath/toolpath.h"

namespace penrelief {
namespace {

using testing::RunPenrelief;
using testing::Scratch;

constexpr Rgb kOrange{0xff, 0xa5, 0x00}, kBlue{0x1f, 0x5f, 0xbf};

// Two pens over the A4 machine, the page drawn at its own scale.
std::string Profile() {
  return "extends = \"" PENRELIEF_SOURCE_DIR
         "/machines/grbl_servo_a4.toml\"\n"
         "name = \"orange and blue\"\n"
         "[[pens]]\nname = \"orange\"\nwidth_mm = 0.4\ncolor = \"orange\"\n"
         "[[pens]]\nname = \"blue\"\nwidth_mm = 0.4\ncolor = \"#1f5fbf\"\n"
         "[pen_change]\npark_mm = [5, 5]\nseconds = 20\n"
         "[page]\nfit = \"none\"\ncenter = false\nmargin_mm = 1\n";
}

// Orange strokes across, blue strokes down: they cross at 3 x 3 points;
// six more blue strokes on their own make the blue part long enough to
// crash in after the pen change.
std::string TwoPenJob(const machine::MachineProfile& m) {
  toolpath::Drawing d = test::BlankPage(200, 280, {"warm", "water"});
  for (int k = 0; k < 3; ++k) {
    d.Add(0, {{20.0, 40.0 + 30 * k}, {120.0, 40.0 + 30 * k}}, 0.4f);
    d.Add(1, {{40.0 + 30 * k, 20.0}, {40.0 + 30 * k, 130.0}}, 0.4f);
  }
  for (int k = 0; k < 6; ++k) d.Add(1, {{140.0 + 8 * k, 20.0}, {140.0 + 8 * k, 60.0}}, 0.4f);
  toolpath::ToolpathParams params;
  params.penOrder = {"orange", "blue"};
  return toolpath::BuildPenPlan(
             d, m, params, false,
             toolpath::PensForLayers(d, m, {{"warm", "orange"}, {"water", "blue"}}))
      .gcode;
}

struct PenRun {
  drivers::PlotResult plot;
  std::vector<std::string> asked;  // the pens the pauses asked for
};

// Plots on `device`, inserting each pen a pause asks for.
PenRun PlotWithPens(sim::Simulator& device, const drivers::GcodeJob& job,
                    const machine::MachineProfile& m, const std::string& journal = "",
                    bool resume = false) {
  std::unique_ptr<drivers::Transport> link = drivers::OpenSimulator(device);
  drivers::PlotOptions opt;
  opt.machine = m;
  opt.journalPath = journal;
  opt.resume = resume;
  PenRun run;
  opt.onPause = [&](const drivers::PauseRequest& q) {
    EXPECT_TRUE(q.pen);
    if (!q.pen) return false;
    run.asked.push_back(q.prompt);
    device.InsertPen(machine::FindPen(m, q.pen->pen.name));
    return true;
  };
  if (!resume) device.InsertPen(machine::FindPen(m, drivers::PenAt(job, 0)->pen.name));
  run.plot = drivers::PlotJob(*link, job, opt);
  return run;
}

// The pen-down length of each part of a job.
std::vector<double> PartLengths(const drivers::GcodeJob& job) {
  std::vector<double> len(job.parts.size(), 0.0);
  for (const drivers::JobLine& l : job.lines)
    if (l.part >= 0) len[static_cast<size_t>(l.part)] += l.penDownMm;
  return len;
}

std::array<uint8_t, 3> PixelAt(const Image& img, double xMm, double yMm, double pxPerMm) {
  const int x = static_cast<int>(xMm * pxPerMm), y = static_cast<int>(yMm * pxPerMm);
  const uint8_t* p = &img.pixels[(static_cast<size_t>(y) * img.width + x) * 3];
  return {p[0], p[1], p[2]};
}

TEST(PenChanges, TheSimulatorsPaperShowsEachPensColourAndTheirOverlap) {
  Scratch dir;
  const machine::MachineProfile m = machine::LoadMachine(dir.Write("pens.toml", Profile()));
  const drivers::GcodeJob job = drivers::ParseJob(TwoPenJob(m), "two.gcode", m);
  sim::Simulator device(sim::ConfigFromMachine(m));
  const PenRun run = PlotWithPens(device, job, m);
  ASSERT_EQ(run.plot.stream.stop, drivers::StopKind::Finished) << run.plot.stream.message;
  ASSERT_EQ(run.asked.size(), 1u);
  EXPECT_EQ(run.asked[0], "insert pen 'blue' (0.4 mm, #1f5fbf), then press Enter");
  const sim::SimReport rep = device.Report();
  EXPECT_EQ(rep.penChanges, 1);
  ASSERT_EQ(rep.pens.size(), 2u);
  EXPECT_EQ(rep.pens[0].name, "orange");
  const std::vector<double> len = PartLengths(job);
  EXPECT_NEAR(len[0], 300.0, 1e-6);
  EXPECT_NEAR(len[1], 570.0, 1e-6);
  EXPECT_NEAR(rep.pens[0].penDownMm, len[0], 0.01);
  EXPECT_NEAR(rep.pens[1].penDownMm, len[1], 0.01);
  EXPECT_EQ(rep.pens[0].penLifts, 3);
  EXPECT_EQ(rep.pens[1].penLifts, 9);
  EXPECT_NEAR(rep.pens[0].seconds + rep.pens[1].seconds, rep.plotSeconds, 0.5);

  // The area's top-left is (0, 0): the page lies at the margin, 1 mm in.
  const Image ink = sim::CanvasImage(device);
  ASSERT_EQ(ink.channels, 3);
  const double ppm = ink.width / m.areaWidthMm;
  auto at = [&](double x, double y) { return PixelAt(ink, x + 1, y + 1, ppm); };
  const std::array<uint8_t, 3> paper{255, 255, 255}, orange{kOrange.r, kOrange.g, kOrange.b},
      blue{kBlue.r, kBlue.g, kBlue.b};
  // Where only one pen drew, its colour; where both crossed, the colours
  // multiplied (orange filters blue: (0x1f, 0x5f x 0xa5 / 255, 0)).
  EXPECT_EQ(at(30, 40), orange);
  EXPECT_EQ(at(110, 70), orange);
  EXPECT_EQ(at(40, 30), blue);
  EXPECT_EQ(at(100, 125), blue);
  EXPECT_EQ(at(164, 50), blue);
  EXPECT_EQ(at(40, 40), (std::array<uint8_t, 3>{0x1f, 61, 0}));
  EXPECT_EQ(at(30, 30), paper);
  int64_t counts[3] = {0, 0, 0};  // orange only, blue only, both
  for (size_t p = 0; p < ink.pixels.size() / 3; ++p) {
    const uint8_t* c = &ink.pixels[3 * p];
    counts[0] += c[0] == orange[0] && c[1] == orange[1] && c[2] == orange[2];
    counts[1] += c[0] == blue[0] && c[1] == blue[1] && c[2] == blue[2];
    counts[2] += c[0] == 0x1f && c[1] == 61 && c[2] == 0;
  }
  std::printf("two pens on the simulator's paper: %lld orange, %lld blue, %lld both pixels\n",
              static_cast<long long>(counts[0]), static_cast<long long>(counts[1]),
              static_cast<long long>(counts[2]));
  EXPECT_GT(counts[0], 0);
  EXPECT_GT(counts[1], 0);
  // Nine crossings of two 0.4 mm strokes at 10 px/mm: about 9 x 16 pixels.
  EXPECT_GT(counts[2], 9 * 8);
  EXPECT_LT(counts[2], 9 * 32);
}

TEST(PenChanges, ACrashInTheSecondPensPartResumesWithThatPenWithoutRedrawingTheFirst) {
  Scratch dir;
  const machine::MachineProfile m = machine::LoadMachine(dir.Write("pens.toml", Profile()));
  const std::string text = TwoPenJob(m);
  const std::string jobPath = dir.Write("two.gcode", text);
  const drivers::GcodeJob job = drivers::ParseJob(text, jobPath, m);
  ASSERT_EQ(job.parts.size(), 2u);
  sim::Simulator whole(sim::ConfigFromMachine(m));
  ASSERT_EQ(PlotWithPens(whole, job, m).plot.stream.stop, drivers::StopKind::Finished);

  // Cases: the link drops at lines across the blue part, past the lines the
  // receive buffer holds ahead of the pen change.
  const int64_t blueFrom = job.parts[1].firstLine, total = static_cast<int64_t>(job.lines.size());
  int cases = 0;
  for (int64_t drop = blueFrom + 16; drop < total - 2; drop += 7, ++cases) {
    std::remove(drivers::JournalPathFor(jobPath).c_str());
    sim::SimConfig config = sim::ConfigFromMachine(m);
    config.faults.dropAfterLines = drop;
    sim::Simulator device(config);
    const PenRun first = PlotWithPens(device, job, m, drivers::JournalPathFor(jobPath));
    ASSERT_EQ(first.plot.stream.stop, drivers::StopKind::LinkLost) << first.plot.stream.message;
    ASSERT_EQ(first.asked.size(), 1u);
    const std::optional<drivers::JournalRecord> rec =
        drivers::ReadJournal(drivers::JournalPathFor(jobPath));
    ASSERT_TRUE(rec);
    EXPECT_GE(rec->done, blueFrom) << "the journal puts the stop in the blue part";
    // The board lost its pen: someone takes it out; the resume asks for blue.
    device.InsertPen(0);
    device.Reconnect();
    const PenRun second = PlotWithPens(device, job, m, drivers::JournalPathFor(jobPath), true);
    ASSERT_EQ(second.plot.stream.stop, drivers::StopKind::Finished) << second.plot.stream.message;
    ASSERT_EQ(second.asked.size(), 1u) << "drop at line " << drop;
    EXPECT_EQ(second.asked[0], "insert pen 'blue' (0.4 mm, #1f5fbf), then press Enter");
    EXPECT_GE(second.plot.resume.from, blueFrom);
    const sim::SimReport a = whole.Report(), b = device.Report();
    ASSERT_EQ(b.pens.size(), 2u);
    // Orange drew once (the orange it drew after the crash is nothing), blue
    // is whole, within what a cut move redraws.
    EXPECT_NEAR(b.pens[0].penDownMm, a.pens[0].penDownMm, 0.01) << "drop at line " << drop;
    EXPECT_NEAR(b.pens[1].penDownMm, a.pens[1].penDownMm, 0.5) << "drop at line " << drop;
    EXPECT_GE(b.pens[1].penDownMm, a.pens[1].penDownMm - 0.05) << "drop at line " << drop;
    // And each pen's ink lies where the uninterrupted plot put it.
    const std::vector<uint8_t>& ma = whole.PenMask();
    const std::vector<uint8_t>& mb = device.PenMask();
    ASSERT_EQ(ma.size(), mb.size());
    int64_t differ = 0;
    for (size_t p = 0; p < ma.size(); ++p) differ += ma[p] != mb[p];
    EXPECT_LT(differ, 40) << "drop at line " << drop;
  }
  EXPECT_GE(cases, 4);
}

// A child process with stdin and stderr as pipes.
struct Child {
  pid_t pid = -1;
  int in = -1, err = -1;
  std::string errText;
  // Reads stderr until `text` shows or `timeoutS` passes; true when it showed.
  bool WaitFor(const std::string& text, double timeoutS) {
    const double until = SteadySeconds() + timeoutS;
    while (errText.find(text) == std::string::npos) {
      if (SteadySeconds() > until) return false;
      pollfd p{err, POLLIN, 0};
      if (poll(&p, 1, 50) <= 0) continue;
      char buf[512];
      const ssize_t n = read(err, buf, sizeof buf);
      if (n <= 0) return errText.find(text) != std::string::npos;
      errText.append(buf, static_cast<size_t>(n));
    }
    return true;
  }
  bool Running() {
    int status = 0;
    return waitpid(pid, &status, WNOHANG) == 0;
  }
  int Wait() {
    WaitFor("\x01", 120.0);  // no such text: reads stderr to its end
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
};

Child Spawn(const std::vector<std::string>& args, int stdoutFd = -1) {
  int in[2], err[2];
  EXPECT_EQ(pipe(in), 0);
  EXPECT_EQ(pipe(err), 0);
  Child c;
  c.pid = fork();
  if (c.pid == 0) {
    if (chdir(PENRELIEF_SOURCE_DIR) != 0) _exit(127);
    dup2(in[0], 0);
    dup2(err[1], 2);
    if (stdoutFd >= 0) dup2(stdoutFd, 1);
    close(in[1]);
    close(err[0]);
    alarm(120);
    test::ExecPenrelief(args);
  }
  close(in[0]);
  close(err[1]);
  c.in = in[1];
  c.err = err[0];
  return c;
}

TEST(PenChanges, PlotThroughAPtyWaitsAtThePenChangeUntilTold) {
  Scratch dir;
  const std::string profile = dir.Write("pens.toml", Profile());
  const machine::MachineProfile m = machine::LoadMachine(profile);
  const std::string jobPath = dir.Write("two.gcode", TwoPenJob(m));
  const drivers::GcodeJob job = drivers::LoadJob(jobPath, m);
  // The served plotter for one client, ten times real time, its pen trace kept.
  int out[2];
  ASSERT_EQ(pipe(out), 0);
  Child server = Spawn({"simulate", "--pty", "--once", "--speed", "10", "--machine", profile,
                        "--trace", dir.File("trace.json")},
                       out[1]);
  close(out[1]);
  std::string device;
  char ch;
  while (read(out[0], &ch, 1) == 1 && ch != '\n') device.push_back(ch);
  close(out[0]);
  ASSERT_EQ(device.rfind("/dev/pts/", 0), 0u) << device;

  Child plot = Spawn({"plot", jobPath, "--port", device, "--machine", profile});
  ASSERT_TRUE(plot.WaitFor("insert pen 'blue' (0.4 mm, #1f5fbf), then press Enter", 90))
      << plot.errText;
  // Told nothing, the plot waits and the device stays at the pause: nothing
  // after the M0 is acknowledged.
  const double waited = SteadySeconds();
  usleep(1500 * 1000);
  EXPECT_TRUE(plot.Running());
  const std::optional<drivers::JournalRecord> rec =
      drivers::ReadJournal(drivers::JournalPathFor(jobPath));
  ASSERT_TRUE(rec);
  EXPECT_EQ(rec->acked, job.parts[1].firstLine) << "acknowledged up to the M0, not past it";
  EXPECT_EQ(rec->done, job.parts[1].firstLine);
  const double waitedS = SteadySeconds() - waited;
  // Told to go on (Enter), it finishes.
  ASSERT_EQ(write(plot.in, "\n", 1), 1);
  EXPECT_EQ(plot.Wait(), 0) << plot.errText;
  EXPECT_EQ(server.Wait(), 0) << server.errText;
  // Answered through a pipe, which echoes nothing, the prompt's line is still ended.
  EXPECT_NE(plot.errText.find("then press Enter \n"), std::string::npos) << plot.errText;
  // The served plotter drew the orange strokes, then nothing while the plot
  // waited (10 virtual seconds a wall second), then the blue ones.
  const nlohmann::json trace = nlohmann::json::parse(ReadFile(dir.File("trace.json")));
  const auto& lines = trace.at("polylines");
  ASSERT_EQ(lines.size(), 12u);
  const double orangeEnd = lines[2].back()[2].get<double>();
  const double blueStart = lines[3].front()[2].get<double>();
  std::printf("pty: the device held %.1f virtual s at the pen change (%.1f wall s at 10x)\n",
              blueStart - orangeEnd, waitedS);
  EXPECT_GT(blueStart - orangeEnd, 10 * waitedS * 0.9);
}

TEST(PenChanges, OnePensPartPlotsAlone) {
  Scratch dir;
  const std::string profile = dir.Write("pens.toml", Profile());
  const machine::MachineProfile m = machine::LoadMachine(profile);
  const std::string jobPath = dir.Write("two.gcode", TwoPenJob(m));
  Child plot = Spawn({"plot", jobPath, "--sim", "--machine", profile, "--pen", "blue", "--report",
                      dir.File("r.json")});
  ASSERT_TRUE(plot.WaitFor("insert pen 'blue'", 60)) << plot.errText;
  ASSERT_EQ(write(plot.in, "\n", 1), 1);
  ASSERT_EQ(plot.Wait(), 0) << plot.errText;
  const nlohmann::json r = nlohmann::json::parse(ReadFile(dir.File("r.json")));
  EXPECT_NEAR(r.at("pen_down_mm").get<double>(), 570.0, 0.01);
  EXPECT_EQ(r.at("pen_changes").get<int>(), 0);
  EXPECT_EQ(r.at("pens").at(0).at("name"), "blue");

  testing::RunResult bad =
      RunPenrelief({"plot", jobPath, "--sim", "--machine", profile, "--pen", "green"});
  EXPECT_EQ(bad.exitCode, 2) << bad.err;
  EXPECT_NE(bad.err.find("--pen \"green\": the job draws with the pens 'orange', 'blue'"),
            std::string::npos)
      << bad.err;
}

TEST(PenChanges, OnePensPartKeepsTheFilesLineNumbers) {
  // plot --pen's job is the file's lines at their own numbers (the rest
  // blank), so --from-line and the journal mean the same line either way.
  Scratch dir;
  const machine::MachineProfile m = machine::LoadMachine(dir.Write("pens.toml", Profile()));
  const std::string text = TwoPenJob(m);
  const drivers::GcodeJob whole = drivers::ParseJob(text, "two.gcode", m, {});
  std::map<int, std::string> byLine;
  for (const drivers::JobLine& l : whole.lines) byLine[l.fileLine] = l.text;
  for (const char* pen : {"orange", "blue"}) {
    const drivers::GcodeJob part =
        drivers::ParseJob(drivers::PenPartText(text, whole, pen), "part", m, {});
    ASSERT_EQ(part.parts.size(), 1u) << pen;
    EXPECT_EQ(part.parts[0].pen.pen.name, pen);
    EXPECT_LT(part.lines.size(), whole.lines.size()) << pen;
    for (const drivers::JobLine& l : part.lines)
      EXPECT_EQ(l.text, byLine[l.fileLine]) << pen << ", line " << l.fileLine;
  }
  // The advice after a lost position names the job as plot was given it.
  drivers::GcodeJob part =
      drivers::ParseJob(drivers::PenPartText(text, whole, "blue"), "two.gcode (pen 'blue')", m, {});
  part.plotArgs = "two.gcode --pen blue";
  EXPECT_NE(drivers::LostPositionAdvice(part, "/dev/ttyUSB0", 12)
                .find("`penrelief plot two.gcode --pen blue --port /dev/ttyUSB0 --resume "
                      "--from-line 12`"),
            std::string::npos);
}

TEST(PenChanges, PreflightRefusesAJobWithPensOnAProfileWithoutThemBeforeAByteIsSent) {
  Scratch dir;
  const machine::MachineProfile m = machine::LoadMachine(dir.Write("pens.toml", Profile()));
  const std::string jobPath = dir.Write("two.gcode", TwoPenJob(m));
  // A one-pen profile of that name: the header matches, the pens do not.
  const std::string one =
      dir.Write("one.toml", "extends = \"" PENRELIEF_SOURCE_DIR
                            "/machines/grbl_servo_a4.toml\"\nname = \"orange and blue\"\n");
  // The port does not exist: pre-flight answers before it is opened.
  testing::RunResult r =
      RunPenrelief({"plot", jobPath, "--port", dir.File("no-such-tty"), "--machine", one});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("the job draws with 2 pens ('orange', 'blue') and changes pens 1 time"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("has one [pen] and no [[pens]]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("refused before sending"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("no-such-tty"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // A profile whose pens lack one of the job's.
  const std::string other =
      dir.Write("other.toml", "extends = \"" PENRELIEF_SOURCE_DIR
                              "/machines/grbl_servo_a4.toml\"\nname = \"orange and blue\"\n"
                              "[[pens]]\nname = \"orange\"\nwidth_mm = 0.4\n");
  r = RunPenrelief({"plot", jobPath, "--sim", "--machine", other});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("the job's pen \"blue\" is not one of the pens of"), std::string::npos)
      << r.err;
}

// The top-level groups of an SVG: label, id, stroke, and whether Inkscape
// takes it as a layer; read with a real XML parser.
struct Layer {
  std::string label, id, stroke;
  bool inkscapeLayer = false;
  size_t paths = 0;
};
std::vector<Layer> TopLayers(const std::string& path) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_file(path.c_str());
  EXPECT_TRUE(parsed) << parsed.description();
  std::vector<Layer> out;
  for (pugi::xml_node g : doc.child("svg").children("g")) {
    Layer l;
    l.label = g.attribute("inkscape:label").value();
    l.id = g.attribute("id").value();
    l.stroke = g.attribute("stroke").value();
    l.inkscapeLayer = std::string(g.attribute("inkscape:groupmode").value()) == "layer";
    l.paths = g.select_nodes(".//path | .//polyline").size();  // the drawing, the plan
    out.push_back(l);
  }
  return out;
}

// vpype's layer of a label: its first run of digits (vpype.io's _extract_digit_group).
int VpypeLayer(const std::string& label) {
  const size_t a = label.find_first_of("0123456789");
  if (a == std::string::npos) return -1;
  return std::stoi(label.substr(a, label.find_first_not_of("0123456789", a) - a));
}

TEST(PenChanges, TheSvgHasOneInkscapeLayerPerPenInItsColour) {
  Scratch dir;
  const std::string machinePath = PENRELIEF_SOURCE_DIR "/machines/grbl_servo_a4_pens.toml";
  testing::RunResult r = RunPenrelief({"render", "scenes/plot_a4_pens.toml", "--machine",
                                       machinePath, "-o", dir.File("pens.svg"), "--gcode",
                                       dir.File("pens.gcode"), "--plan", dir.File("plan.svg")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::vector<std::pair<std::string, std::string>> want = {
      {"1 fine", "#000000"}, {"2 bold", "#000000"}, {"3 blue", "#1f5fbf"}};
  for (const std::string& file : {dir.File("pens.svg"), dir.File("plan.svg")}) {
    std::vector<Layer> layers = TopLayers(file);
    ASSERT_EQ(layers.size(), 3u) << file;
    for (size_t k = 0; k < 3; ++k) {
      EXPECT_TRUE(layers[k].inkscapeLayer) << file;
      EXPECT_EQ(layers[k].label, want[k].first) << file;
      EXPECT_EQ(layers[k].stroke, want[k].second) << file;
      EXPECT_EQ(layers[k].id, "pen-" + std::to_string(k + 1)) << file;
      EXPECT_EQ(VpypeLayer(layers[k].label), static_cast<int>(k + 1)) << file;  // AxiDraw's too
      EXPECT_GT(layers[k].paths, 0u) << file << " " << layers[k].label;
    }
  }
  // A layer mapped to a pen the profile lacks: one line naming the key and the pens it has.
  const std::string bad = dir.Write("bad.toml", "extends = \"" PENRELIEF_SOURCE_DIR
                                                "/scenes/plot_a4_pens.toml\"\n[pens]\n"
                                                "water = \"green\"\n");
  testing::RunResult e =
      RunPenrelief({"render", bad, "--machine", machinePath, "-o", dir.File("bad.svg")});
  EXPECT_EQ(e.exitCode, 2) << e.err;
  EXPECT_NE(e.err.find("pens.water = \"green\" is not a pen of"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("which has 'fine', 'bold' and 'blue'"), std::string::npos) << e.err;
  EXPECT_EQ(std::count(e.err.begin(), e.err.end(), '\n'), 1) << e.err;
  EXPECT_FALSE(test::FileExists(dir.File("bad.svg")));
  // penrelief's own SVG reader sends each pen's layer to that pen, as the job did.
  const machine::MachineProfile m = machine::LoadMachine(machinePath);
  const toolpath::Drawing read = toolpath::ReadSvgDrawing(dir.File("pens.svg"));
  EXPECT_EQ(read.layers, (std::vector<std::string>{"1 fine", "2 bold", "3 blue"}));
  EXPECT_EQ(toolpath::PensForLayers(read, m, {}), (std::vector<int>{0, 1, 2}));
  const drivers::GcodeJob job = drivers::LoadJob(dir.File("pens.gcode"), m);
  ASSERT_EQ(job.parts.size(), 3u);
  EXPECT_EQ(job.parts[2].pen.pen.name, "blue");

  // Inkscape itself, where it is installed: the three layers, and the blue
  // one drawn alone comes out blue.
  if (std::system("inkscape --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no inkscape";
  const std::string query = dir.File("query.txt"), png = dir.File("blue.png");
  ASSERT_EQ(
      std::system(("inkscape --query-all " + dir.File("pens.svg") + " > " + query + " 2>/dev/null")
                      .c_str()),
      0);
  const std::string ids = ReadFile(query);
  for (const char* id : {"\npen-1,", "\npen-2,", "\npen-3,", "\npen-3-water,"})
    EXPECT_NE(ids.find(id), std::string::npos) << id;
  ASSERT_EQ(std::system(("inkscape --export-id=pen-3 --export-id-only --export-type=png "
                         "--export-background=white --export-background-opacity=1 "
                         "--export-filename=" +
                         png + " " + dir.File("pens.svg") + " > /dev/null 2>&1")
                            .c_str()),
            0);
  const Image blue = DecodePng(ReadFile(png), png);
  int64_t inked = 0, bluish = 0;
  for (size_t p = 0; p + 2 < blue.pixels.size(); p += static_cast<size_t>(blue.channels)) {
    const uint8_t* c = &blue.pixels[p];
    if (c[0] > 240 && c[1] > 240 && c[2] > 240) continue;
    ++inked;
    bluish += c[2] > c[0] + 5 && c[2] > c[1];  // blue, or blue fading into the paper
  }
  std::printf("inkscape: pen-3 alone has %lld inked pixels, %lld of them blue\n",
              static_cast<long long>(inked), static_cast<long long>(bluish));
  EXPECT_GT(inked, 100);
  EXPECT_GT(bluish, inked * 9 / 10);
}

}  // namespace
}  // namespace penrelief
