// Hachures against the paper's drainage form lines, each case in the same
// run: tone (the simulated plot's ink blurred at 1 mm against the target
// tone W / MW), spacing, direction against the exact fall line, continuity,
// plot time, and the speed of the Figure 13 view with hachures.
#include <time.h>
#include <numbers>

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
#include "core/png_io.h"
#include "core/timer.h"
#include "machine/profile.h"
#include "render/lines/fall_lines.h"
#include "render/lines/hachure_stage.h"
#include "render/lines/stroke_io.h"
#include "render/scene/machine_view.h"
#include "render/scene/pipeline.h"

namespace penrelief::bench {
namespace {

std::string Src(const std::string& rel) {
  return std::string(PENRELIEF_SOURCE_DIR) + "/" + rel;
}

double CpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Share of form-line length (sampled every 0.05 mm) closer than `r` to another form line.
double CrowdedShare(const lines::StrokeSet& set, double r) {
  struct Sample {
    glm::vec2 p;
    uint32_t stroke;
  };
  std::vector<Sample> samples;
  for (uint32_t k = 0; k < set.strokes.size(); ++k) {
    const lines::StrokeSet::Stroke& s = set.strokes[k];
    if (s.cls != lines::StrokeClass::FormLine) continue;
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i) {
      glm::dvec2 a = set.page[i], b = set.page[i + 1];
      int n = std::max(1, static_cast<int>(std::ceil(glm::distance(a, b) / 0.05)));
      for (int j = 0; j < n; ++j) samples.push_back({glm::vec2(glm::mix(a, b, (j + 0.5) / n)), k});
    }
  }
  if (samples.empty()) return 0.0;
  const double cell = r;
  const int nx = static_cast<int>(set.pageWidthMm / cell) + 2,
            ny = static_cast<int>(set.pageHeightMm / cell) + 2;
  std::vector<std::vector<uint32_t>> grid(static_cast<size_t>(nx) * ny);
  auto cellOf = [&](glm::vec2 p, int& cx, int& cy) {
    cx = std::clamp(static_cast<int>(p.x / cell), 0, nx - 1);
    cy = std::clamp(static_cast<int>(p.y / cell), 0, ny - 1);
  };
  for (uint32_t i = 0; i < samples.size(); ++i) {
    int cx, cy;
    cellOf(samples[i].p, cx, cy);
    grid[static_cast<size_t>(cy) * nx + cx].push_back(i);
  }
  size_t crowded = 0;
  const float r2 = static_cast<float>(r * r);
  for (const Sample& s : samples) {
    int cx, cy;
    cellOf(s.p, cx, cy);
    bool near = false;
    for (int y = std::max(0, cy - 1); y <= std::min(ny - 1, cy + 1) && !near; ++y)
      for (int x = std::max(0, cx - 1); x <= std::min(nx - 1, cx + 1) && !near; ++x)
        for (uint32_t j : grid[static_cast<size_t>(y) * nx + x]) {
          if (samples[j].stroke == s.stroke) continue;
          glm::vec2 d = samples[j].p - s.p;
          if (d.x * d.x + d.y * d.y < r2) {
            near = true;
            break;
          }
        }
    crowded += near;
  }
  return static_cast<double>(crowded) / static_cast<double>(samples.size());
}

// Length-weighted quantile.
double WeightedQuantile(std::vector<std::pair<double, double>> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  double total = 0;
  for (const auto& x : v) total += x.second;
  double acc = 0;
  for (const auto& x : v) {
    acc += x.second;
    if (acc >= q * total) return x.first;
  }
  return v.back().first;
}

// Page angle (degrees, 0 to 90) of each form-line segment against the exact
// fall line of the surface projected at its midpoint, weighted by page length.
std::vector<std::pair<double, double>> FallLineAngles(const lines::StrokeSet& set,
                                                      const terrain::BSplineSurface& s,
                                                      const terrain::Camera& cam, double minSlope) {
  std::vector<std::pair<double, double>> out;
  for (const lines::StrokeSet::Stroke& st : set.strokes) {
    if (st.cls != lines::StrokeClass::FormLine) continue;
    for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i) {
      glm::dvec2 seg = set.page[i + 1] - set.page[i];
      double len = glm::length(seg);
      if (!(len > 1e-6)) continue;
      glm::dvec3 mid = 0.5 * (set.world[i] + set.world[i + 1]);
      std::optional<glm::dvec2> uv = lines::FastParamsAtXY(s, {mid.x, mid.y});
      if (!uv) continue;
      lines::FallSample f = lines::SampleFall(s, *uv);
      if (f.slope < minSlope) continue;
      glm::dvec2 d = -f.gradient / f.slope;
      glm::dvec3 fall(d.x, d.y, -f.slope);
      double eps = 0.01 / cam.PxPerMetre(cam.Depth(f.p));  // a hundredth of a pixel
      glm::dvec2 a = cam.Project(f.p).px, b = cam.Project(f.p + eps * fall).px;
      glm::dvec2 pf = b - a;
      if (!(glm::length(pf) > 0)) continue;
      double c = std::abs(glm::dot(seg, pf)) / (len * glm::length(pf));
      out.push_back({std::acos(std::clamp(c, 0.0, 1.0)) * 180 / std::numbers::pi, len});
    }
  }
  return out;
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream f(path);
  if (!f) ThrowData(path + ": cannot read");
  return nlohmann::json::parse(f);
}

struct Case {
  std::string name;
  std::string scene;
  std::string machine;
};

// The cases the hachure table compares, each scene on its machine.
std::vector<Case> HachureCases() {
  return {
      {"plot_a4, drainage", "scenes/plot_a4.toml", "machines/grbl_servo_a4.toml"},
      {"plot_a4, hachures", "scenes/plot_a4_hachures.toml", "machines/grbl_servo_a4.toml"},
      {"plot_a4, hachures, d_test = d_sep / 2, density 1", "bench/scenes/plot_a4_hachures_jl.toml",
       "machines/grbl_servo_a4.toml"},
      {"plot_a4, hachures, d_test = d_sep / 2, density 1.4",
       "bench/scenes/plot_a4_hachures_jl_dense.toml", "machines/grbl_servo_a4.toml"},
      {"plot_a4, hachures and skeleton", "bench/scenes/plot_a4_hachures_skeleton.toml",
       "machines/grbl_servo_a4.toml"},
      {"Figure 13 on A3, drainage", "scenes/fig13.toml", "machines/grbl_servo_a3.toml"},
      {"Figure 13 on A3, hachures", "scenes/fig13_hachures.toml", "machines/grbl_servo_a3.toml"},
      {"Zion 1:25,000, drainage", "scenes/zion_map_drainage.toml", "machines/grbl_servo_a3.toml"},
      {"Zion 1:25,000, hachures", "scenes/zion_map.toml", "machines/grbl_servo_a3.toml"},
  };
}

// The page length of each visible stroke of class `cls`, in order.
std::vector<double> StrokeLengthsMm(const lines::StrokeSet& vis, lines::StrokeClass cls) {
  std::vector<double> lens;
  for (const lines::StrokeSet::Stroke& s : vis.strokes) {
    if (s.cls != cls) continue;
    double len = 0;
    for (uint32_t j = s.first; j + 1 < s.first + s.count; ++j)
      len += glm::distance(vis.page[j], vis.page[j + 1]);
    lens.push_back(len);
  }
  return lens;
}

// The case by the command line into files at `stem`: the drawing, its target
// tone, its job and the simulated plot; false when the simulator refuses the
// plot (a result too: the table says so).
bool RenderAndPlot(const Case& k, const std::string& stem) {
  const std::string bin = PENRELIEF_BINARY;
  std::string cmd = bin + " render " + Src(k.scene) + " --machine " + Src(k.machine) + " -o " +
                    stem + ".svg --tone " + stem + "_tone.png --gcode " + stem + ".gcode --png " +
                    stem + ".png > /dev/null";
  if (std::system(cmd.c_str()) != 0) ThrowData("bench hachures: failed: " + cmd);
  std::string plotCmd = bin + " plot " + stem + ".gcode --machine " + Src(k.machine) +
                        " --sim --png " + stem + "_ink.png --report " + stem +
                        "_plot.json > /dev/null";
  return std::system(plotCmd.c_str()) == 0;
}

// One case's row: the plotted ink's tone against the target, the drawing's
// crowding, directions and stroke lengths, and the plot's time and pen.
std::vector<std::string> HachureRow(const Case& k, const std::string& stem) {
  const bool plotted = RenderAndPlot(k, stem);
  // The same drawing in process, for the geometry.
  machine::MachineProfile machine = machine::LoadMachine(Src(k.machine));
  scene::Scene scene = scene::SceneForMachine(scene::LoadScene(Src(k.scene)), machine);
  scene::DrawingJob job = scene::BuildDrawingJob(scene);
  const terrain::Camera& cam = job.mesh.camera;
  const lines::StrokeSet& vis = job.drawing.visible;

  PaperFit fit;
  if (plotted) {
    Image ink = ReadPng(stem + "_ink.png"), tone = ReadPng(stem + "_tone.png");
    const double inkPxPerMm = ink.width / machine.areaWidthMm;
    // Placed as the toolpath places it: the page is the area less its margins, centred, scale 1.
    glm::dvec2 offset((machine.areaWidthMm - cam.pageWidthMm()) / 2,
                      (machine.areaHeightMm - cam.pageHeightMm()) / 2);
    fit = ComparePaper(ink, tone, cam, offset, 1.0, inkPxPerMm);
  }
  double crowded = CrowdedShare(vis, 0.8 * machine.penWidthMm);
  std::vector<std::pair<double, double>> ang =
      FallLineAngles(vis, *job.mesh.terrain.surface, cam, scene.style.minSlope);
  std::vector<double> lens = StrokeLengthsMm(vis, lines::StrokeClass::FormLine);
  std::vector<std::string> row = {
      k.name,
      plotted ? Fixed(fit.correlation, 3) : "-",
      plotted ? Fixed(fit.mae, 3) : "-",
      plotted ? Fixed(fit.meanTarget, 2) + " / " + Fixed(fit.meanInk, 2) : "-",
      Fixed(100 * crowded, 2) + "%",
      Fixed(WeightedQuantile(ang, 0.5), 2),
      Fixed(WeightedQuantile(ang, 0.9), 2),
      std::to_string(lens.size()),
      Fixed(lens.empty() ? 0.0 : Median(lens), 1)};
  if (plotted) {
    nlohmann::json plot = ReadJson(stem + "_plot.json");
    row.push_back(Fixed(plot["plot_seconds"].get<double>(), 0));
    row.push_back(std::to_string(plot["pen_lifts"].get<int64_t>()));
    row.push_back(Fixed(plot["pen_down_mm"].get<double>() / 1000, 1));
  } else {
    row.insert(row.end(), {"simulator alarm", "-", "-"});
  }
  return row;
}

// Silhouettes: the contour generator of the exact surface against the
// mesh's facet edges, as visible pieces on the machine's page.
void EmitSilhouettes(const Options& opt, const std::vector<Case>& cases) {
  Table sil({"case", "silhouettes", "pieces", "median piece mm", "length-weighted median mm",
             "longest mm", "total mm", "seconds"});
  for (const Case& k : cases) {
    machine::MachineProfile machine = machine::LoadMachine(Src(k.machine));
    for (lines::SilhouetteMode mode :
         {lines::SilhouetteMode::Contour, lines::SilhouetteMode::Facets}) {
      scene::Scene scene = scene::SceneForMachine(scene::LoadScene(Src(k.scene)), machine);
      scene.hachures.silhouettes = mode;
      scene::DrawingJob job = scene::BuildDrawingJob(scene);
      std::vector<double> lens =
          StrokeLengthsMm(job.drawing.visible, lines::StrokeClass::Silhouette);
      std::vector<std::pair<double, double>> weighted;
      double total = 0;
      for (double l : lens) {
        weighted.push_back({l, l});
        total += l;
      }
      sil.Add({k.name, mode == lines::SilhouetteMode::Contour ? "contour generator" : "facet edges",
               std::to_string(lens.size()), Fixed(lens.empty() ? 0.0 : Median(lens), 2),
               Fixed(WeightedQuantile(weighted, 0.5), 1),
               Fixed(lens.empty() ? 0.0 : *std::max_element(lens.begin(), lens.end()), 1),
               Fixed(total, 0), Fixed(job.drawing.times.silhouettes, 3)});
    }
  }
  Emit(opt, "hachures_silhouettes",
       "Visible silhouette pieces of the hachure drawings (render --machine): the exact "
       "surface's contour generator (style.silhouettes = \"contour\", pieces under "
       "hachure_min_length_mm dropped) against the mesh's facet edges (\"facets\")",
       sil);
}

}  // namespace

void BenchHachures(const Options& opt) {
  const std::vector<Case> cases = HachureCases();
  Table t({"case", "tone corr", "tone MAE", "mean tone / ink", "crowded < 0.8 pen",
           "angle median deg", "angle p90 deg", "form strokes", "median stroke mm", "plot time s",
           "pen lifts", "pen-down m"});
  for (size_t c = 0; c < cases.size(); ++c)
    t.Add(HachureRow(cases[c], opt.scratch + "/hachures_case" + std::to_string(c)));
  Emit(opt, "hachures",
       "Hachures and the paper's drainage form lines, for the pen (render --machine; the ink is "
       "plot --sim --png blurred at 1 mm against render --tone)",
       t);
  EmitSilhouettes(opt, {cases[1], cases[6]});
}

void BenchHachuresSpeed(const Options& opt) {
  // Speed: the Figure 13 view at 1600 x 1000 with hachures, DEM to SVG, in process.
  scene::Scene scene = scene::LoadScene(Src("scenes/fig13_hachures.toml"));
  scene.view.widthPx = 1600;
  scene.view.heightPx = 1000;
  std::vector<double> ingest, tess, topo, mask, silh, vis, hach, svg, total, cpu;
  lines::HachureStats hs;
  for (int r = 0; r < opt.runs; ++r) {
    double c0 = CpuSeconds();
    Timer timer;
    scene::DrawingJob job = scene::BuildDrawingJob(scene);
    std::string text = lines::EncodeSvg(job.drawing.visible, {});
    double all = timer.Lap();
    cpu.push_back(CpuSeconds() - c0);
    ingest.push_back(job.mesh.times.ingest + job.mesh.times.surface);
    tess.push_back(job.mesh.times.tessellation);
    topo.push_back(job.mesh.times.topology);
    mask.push_back(job.drawing.times.mask);
    silh.push_back(job.drawing.times.silhouettes + job.drawing.times.visibility);
    hach.push_back(job.drawing.times.formLines);
    svg.push_back(all - job.mesh.times.Total() - job.drawing.times.Total());
    total.push_back(all);
    hs = job.drawing.hachures;
  }
  auto ms = [](const std::vector<double>& v) { return Fixed(1e3 * Median(v), 0); };
  Table s({"DEM to SVG ms", "CPU ms", "ingest", "tessellation", "topology", "mask",
           "silhouettes + clip", "hachures", "SVG", "lines", "steps", "seeds lifted"});
  s.Add({ms(total), ms(cpu), ms(ingest), ms(tess), ms(topo), ms(mask), ms(silh), ms(hach), ms(svg),
         std::to_string(hs.lines), std::to_string(hs.steps), std::to_string(hs.seedsTried)});
  Emit(opt, "hachures_speed",
       "Figure 13's view at 1600 x 1000 with hachures, DEM to SVG in process (medians of " +
           std::to_string(opt.runs) + " runs)",
       s);
}

}  // namespace penrelief::bench
