// Pen first (issue 22): the drawings a user gets by default, on the paper the
// simulated plotter inks. For each case the command line draws it (render,
// with its target tone), makes its job for the machine and plots it on the
// simulator (plot --sim --png); the ink blurred at 1 mm is then compared with
// the target tone: its solid blacks (terrain above 85% and 70% ink), its
// correlation and mean error, the share of the tone W / MW (before the
// ceiling) in its lightest and darkest tenth, how strongly hachure ends line
// up across the slope, and the plot time.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bench/bench.h"
#include "bench/paper.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "machine/profile.h"
#include "render/lines/hachure_stage.h"
#include "render/lines/line_ends.h"
#include "render/scene/machine_view.h"
#include "render/scene/pipeline.h"
#include "render/scene/starter_scene.h"
#include "toolpath/strokes_json.h"
#include "toolpath/toolpath.h"

namespace penrelief::bench {
namespace {

void Run(const std::string& cmd) {
  if (std::system((cmd + " > /dev/null").c_str()) != 0) ThrowData("bench pen: failed: " + cmd);
}

struct PenCase {
  std::string name;
  std::string input;      // a scene or a DEM, relative to the source tree
  std::string overrides;  // TOML over it (a scene extending it), or empty
  std::string machine;    // empty: the default machine, the drawing as it is (as the demo plots)
};

// A source tree and its penrelief: this one, or another (an older main) to compare with.
struct Build {
  std::string src, binary;
  bool ceiling = true;  // its render --tone is within style.max_tone
};

// The form lines of a stroke dump read back, on the page (what the end measure needs).
lines::StrokeSet FormLinesOf(const toolpath::Drawing& d) {
  lines::StrokeSet set;
  set.pageWidthMm = d.pageWidthMm;
  set.pageHeightMm = d.pageHeightMm;
  for (const toolpath::Drawing::Line& l : d.lines) {
    if (d.layers[l.layer] != "form-lines") continue;
    std::vector<glm::dvec2> page(d.pts.begin() + l.first, d.pts.begin() + l.first + l.count);
    set.Add(lines::StrokeClass::FormLine, std::vector<glm::dvec3>(page.size()),
            std::vector<float>(page.size(), 1.0f), page);
  }
  return set;
}

std::vector<std::string> MeasureCase(const PenCase& k, const Build& b, const std::string& stem) {
  const std::string in = b.src + "/" + k.input;
  // The scene drawn: the build's own starter scene of a DEM, or the scene, or one over either.
  std::string scenePath = in;
  if (!scene::IsSceneFile(in)) {
    scenePath = stem + "_starter.toml";
    Run(b.binary + " scene " + in + " -o " + scenePath);
  }
  if (!k.overrides.empty()) {
    WriteFileAtomic(stem + ".toml", "extends = \"" + scenePath + "\"\n" + k.overrides);
    scenePath = stem + ".toml";
  }
  const std::string drawn = k.overrides.empty() ? in : scenePath;  // a DEM as users draw it
  const std::string machinePath =
      k.machine.empty() ? machine::DefaultMachinePath() : b.src + "/" + k.machine;
  const std::string forMachine = k.machine.empty() ? "" : " --machine " + machinePath;
  Run(b.binary + " render " + drawn + forMachine + " -o " + stem + ".svg --tone " + stem +
      "_tone.png --gcode " + stem + ".gcode --strokes " + stem + ".json");
  Run(b.binary + " plot " + stem + ".gcode --machine " + machinePath + " --sim --png " + stem +
      "_ink.png --report " + stem + "_plot.json");
  machine::MachineProfile machine = machine::LoadMachine(machinePath);
  scene::Scene scene = scene::LoadScene(scenePath);
  if (!k.machine.empty()) scene = scene::SceneForMachine(scene, machine);
  const terrain::Camera cam = scene::BuildMeshJob(scene).camera;
  const toolpath::Drawing strokes = toolpath::ReadStrokesJson(stem + ".json");
  const toolpath::Placement place = toolpath::PlaceOnArea(strokes, machine);
  const Image ink = ReadPng(stem + "_ink.png"), tone = ReadPng(stem + "_tone.png");
  const PaperFit fit =
      ComparePaper(ink, tone, cam, place.offsetMm, place.scale, ink.width / machine.areaWidthMm);
  // Tenths of W / MW: the written tone is within the ceiling, a linear map above min_tone.
  lines::HachureParams h = scene.hachures;
  if (!b.ceiling || h.method != lines::DrawMethod::Hachures) h.maxTone = 1.0;
  const ToneTenths tenths = TenthsOf(tone, lines::CeiledTone(0.1, h), lines::CeiledTone(0.9, h));
  lines::EndAlignmentParams ep;
  ep.penWidthMm = machine.penWidthMm;
  const lines::EndAlignment ends = lines::MeasureEndAlignment(FormLinesOf(strokes), ep);
  nlohmann::json plot = nlohmann::json::parse(std::ifstream(stem + "_plot.json"));
  const bool hachures = scene.hachures.method == lines::DrawMethod::Hachures;
  auto pc = [](double v) { return Fixed(100 * v, 1) + "%"; };
  return {k.name,
          pc(fit.above85),
          pc(fit.above70),
          Fixed(fit.correlation, 3),
          Fixed(fit.mae, 3),
          Fixed(fit.meanTarget, 2) + " / " + Fixed(fit.meanInk, 2),
          hachures ? Fixed(ends.alignment, 2) + " (" + std::to_string(ends.ends) + ")" : "-",
          hachures ? Fixed(ends.SlotGapsPerMetre(), 1) : "-",
          pc(tenths.lightest),
          pc(tenths.darkest),
          Fixed(plot["plot_seconds"].get<double>(), 0),
          std::to_string(plot["pen_lifts"].get<int64_t>())};
}

// The simulated ink (area mm, inkPxPerMm) over the page at `offsetMm`,
// averaged over the pixels of a w x h picture of the page at pxPerMm with
// its origin at originPx: darkness, 1 ink.
std::vector<float> InkAtPicture(const Image& ink, double inkPxPerMm, glm::dvec2 offsetMm, int w,
                                int h, double pxPerMm, glm::dvec2 originPx) {
  std::vector<float> out(static_cast<size_t>(w) * h, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::dvec2 a = offsetMm + (glm::dvec2(x, y) - originPx) / pxPerMm;
      const glm::dvec2 b = a + glm::dvec2(1.0 / pxPerMm);
      const int x0 = std::max(0, static_cast<int>(a.x * inkPxPerMm));
      const int y0 = std::max(0, static_cast<int>(a.y * inkPxPerMm));
      const int x1 = std::min(ink.width, std::max(x0 + 1, static_cast<int>(b.x * inkPxPerMm)));
      const int y1 = std::min(ink.height, std::max(y0 + 1, static_cast<int>(b.y * inkPxPerMm)));
      double sum = 0;
      int n = 0;
      for (int iy = y0; iy < y1; ++iy)
        for (int ix = x0; ix < x1; ++ix, ++n) sum += 1.0 - ink.at(ix, iy)[0] / 255.0;
      out[static_cast<size_t>(y) * w + x] = n ? static_cast<float>(sum / n) : 0.0f;
    }
  return out;
}

// The preview's screenshot (no panel) of the demo's scene at w x h against
// the simulated ink of its plot scaled to the same size, both blurred at 1 mm,
// over the page. Needs a display (xvfb-run).
std::vector<std::string> PreviewAgainstInk(const Build& b, const std::string& stem,
                                           const std::string& inkPng, int w, int h) {
  const std::string scenePath = b.src + "/scenes/plot_a4_hachures.toml";
  Run(b.binary + " preview " + scenePath + " --no-ui --width " + std::to_string(w) + " --height " +
      std::to_string(h) + " --frames 3 --screenshot " + stem + "_shot.png");
  const Image shot = ReadPng(stem + "_shot.png");
  scene::Scene scene = scene::LoadScene(scenePath);
  const terrain::Camera cam = scene::BuildMeshJob(scene).camera;
  machine::MachineProfile machine = machine::LoadMachine(machine::DefaultMachinePath());
  const double k = std::min(shot.width / cam.pageWidthMm(), shot.height / cam.pageHeightMm());
  const int pw = static_cast<int>(std::lround(k * cam.pageWidthMm()));
  const int ph = static_cast<int>(std::lround(k * cam.pageHeightMm()));
  const glm::ivec2 origin((shot.width - pw) / 2, (shot.height - ph) / 2);
  const Image ink = ReadPng(inkPng);
  const glm::dvec2 offsetMm((machine.areaWidthMm - cam.pageWidthMm()) / 2,
                            (machine.areaHeightMm - cam.pageHeightMm()) / 2);
  std::vector<float> paper =
      InkAtPicture(ink, ink.width / machine.areaWidthMm, offsetMm, pw, ph, k, glm::dvec2(0.0));
  std::vector<float> screen(static_cast<size_t>(pw) * ph);
  for (int y = 0; y < ph; ++y)
    for (int x = 0; x < pw; ++x)
      screen[static_cast<size_t>(y) * pw + x] =
          1.0f - shot.at(origin.x + x, origin.y + y)[0] / 255.0f;
  const double raw = Correlation(screen, paper);
  paper = Blur(paper, nullptr, pw, ph, k);
  screen = Blur(screen, nullptr, pw, ph, k);
  double mae = 0;
  for (size_t i = 0; i < paper.size(); ++i) mae += std::abs(paper[i] - screen[i]);
  return {std::to_string(w) + " x " + std::to_string(h), Fixed(k, 2),
          Fixed(Correlation(screen, paper), 3), Fixed(mae / paper.size(), 3), Fixed(raw, 3)};
}

}  // namespace

void BenchPen(const Options& opt) {
  const std::string dir = opt.scratch;
  const std::string a3 = "machines/grbl_servo_a3.toml";
  std::vector<PenCase> cases = {
      {"plot_a4, drainage (the demo before)", "scenes/plot_a4.toml", "", ""},
      {"plot_a4_hachures (the demo)", "scenes/plot_a4_hachures.toml", "", ""},
      {"Zion 1:25,000 map, hachures", "scenes/zion_map.toml", "", a3},
      {"render data/zion_srtm.tif (the quick start)", "data/zion_srtm.tif", "", ""},
      {"render data/SainteHelens.dem", "data/SainteHelens.dem", "", ""},
      {"render data/mongon_aster_dem.tif", "data/mongon_aster_dem.tif", "", ""},
  };
  // PENRELIEF_BENCH_MAX_TONE="0.4 0.5": the demo and the DEMs at each ceiling too.
  if (const char* sweep = std::getenv("PENRELIEF_BENCH_MAX_TONE")) {
    const std::vector<PenCase> base(cases.begin() + 1, cases.end());
    std::istringstream in(sweep);
    for (std::string v; in >> v;)
      for (const PenCase& k : base)
        if (k.machine.empty())
          cases.push_back(
              {k.name + ", max_tone " + v, k.input, "[style]\nmax_tone = " + v + "\n", ""});
  }
  std::vector<std::pair<std::string, Build>> builds = {
      {"", {PENRELIEF_SOURCE_DIR, PENRELIEF_BINARY, true}}};
  // PENRELIEF_BENCH_BEFORE=DIR: the same cases from another checkout's tree and
  // build (DIR/build/app/penrelief), one from before the ceiling, side by side.
  if (const char* before = std::getenv("PENRELIEF_BENCH_BEFORE"))
    builds.push_back({"before: ", {before, std::string(before) + "/build/app/penrelief", false}});
  Table t({"case", "ink > 85%", "ink > 70%", "tone corr", "tone MAE", "mean tone / ink",
           "end alignment (ends)", "slot gaps per m", "W / MW < 0.1", "W / MW > 0.9", "plot time s",
           "pen lifts"});
  for (size_t c = 0; c < cases.size(); ++c)
    for (size_t bi = 0; bi < builds.size(); ++bi) {
      const auto& [label, build] = builds[bi];
      if (bi > 0 && !cases[c].overrides.empty()) continue;
      std::vector<std::string> row = MeasureCase(
          cases[c], build, dir + "/pen_case" + std::to_string(c) + "_" + std::to_string(bi));
      row[0] = label + row[0];
      t.Add(row);
    }
  if (std::getenv("DISPLAY")) {
    Table pv(
        {"build", "window", "px per mm", "corr, 1 mm blur", "MAE, 1 mm blur", "corr, unblurred"});
    for (size_t bi = 0; bi < builds.size(); ++bi)
      for (const auto& [w, h] : {std::pair{640, 400}, std::pair{1600, 1000}}) {
        const std::string stem =
            dir + "/pen_preview" + std::to_string(bi) + "_" + std::to_string(w);
        std::vector<std::string> row = PreviewAgainstInk(
            builds[bi].second, stem, dir + "/pen_case1_" + std::to_string(bi) + "_ink.png", w, h);
        row.insert(row.begin(), bi ? "before" : "this");
        pv.Add(row);
      }
    Emit(opt, "pen_preview",
         "The preview of the demo's scene (preview --no-ui, its screenshot) against the demo's "
         "simulated ink scaled to the same size, over the page",
         pv);
  }
  Emit(opt, "pen",
       "The drawings a user gets, on the simulated paper (render, plot --sim --png; the ink "
       "blurred at 1 mm over the terrain against render --tone; the tone W / MW's lightest and "
       "darkest tenths; end alignment 1 = hachure ends independent along the slope; slot gaps: "
       "white dashes between a line's end and the next line in its slot)",
       t);
}

}  // namespace penrelief::bench
