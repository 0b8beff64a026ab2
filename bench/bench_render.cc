// Drawing benchmarks: Figure 13 from the command line, its stage timings from
// DEM to SVG and PNG, and what the mask resolution does to visibility.
#include <algorithm>
#include <cstdio>
#include <numbers>

#include "bench/bench.h"
#include "bench/page.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/png_io.h"
#include "core/timer.h"
#include "render/lines/stroke_io.h"
#include "render/mesh/raster.h"
#include "render/scene/pipeline.h"

namespace penrelief::bench {
namespace {

// Page length of candidate strokes whose visibility differs between two masks,
// sampled every quarter pixel.
double DifferingLengthMm(const lines::StrokeSet& candidates, const lines::VisibilityMask& a,
                         const lines::VisibilityMask& b, const terrain::Camera& camera) {
  double differing = 0.0;
  for (const lines::StrokeSet::Stroke& s : candidates.strokes)
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i) {
      glm::dvec3 p = candidates.world[i], q = candidates.world[i + 1];
      terrain::ScreenPoint sp = camera.Project(p), sq = camera.Project(q);
      if (sp.depth <= camera.nearM() || sq.depth <= camera.nearM()) continue;
      double lenPx = glm::length(sq.px - sp.px);
      int n = std::max(1, static_cast<int>(std::ceil(lenPx * 4)));
      for (int k = 0; k < n; ++k) {
        glm::dvec3 x = p + (q - p) * ((k + 0.5) / n);
        if (a.Visible(x) != b.Visible(x)) differing += lenPx / n * camera.mmPerPx();
      }
    }
  return differing;
}

// Figure 13 at 1600 x 1000 as a user runs it, `penrelief render
// scenes/fig13.toml -o OUT.svg`: a process each time (the dynamic loader,
// GDAL's and PROJ's start, the file written and synced), after one that warms
// the page cache. Three times opt.runs processes: one is short and the VM noisy.
void EmitCommandLine(const Options& opt) {
  const std::string scenePath = std::string(PENRELIEF_SOURCE_DIR) + "/scenes/fig13.toml";
  const std::string svg = opt.scratch + "/fig13_cli.svg";
  RunPenrelief({"render", scenePath, "-o", svg});
  const std::string before = LoadAverage();
  std::vector<double> seconds, peaks;
  for (int k = 0; k < 3 * opt.runs; ++k) {
    const CliRun run = RunPenrelief({"render", scenePath, "-o", svg});
    if (run.seconds < 0) ThrowData("penrelief_bench: penrelief render scenes/fig13.toml failed");
    seconds.push_back(run.seconds);
    peaks.push_back(run.peakMb);
  }
  Table t({"runs", "median s", "fastest s", "slowest s", "peak RSS MB (median)", "load before",
           "load after"});
  t.Add({std::to_string(seconds.size()), Fixed(Median(seconds), 3),
         Fixed(*std::min_element(seconds.begin(), seconds.end()), 3),
         Fixed(*std::max_element(seconds.begin(), seconds.end()), 3), Fixed(Median(peaks), 0),
         before, LoadAverage()});
  Emit(opt, "render_cli", "Figure 13 at 1600 x 1000 from the command line, a process a run", t);
}

// Stage timings, DEM to SVG and PNG: the "render_stages" table over opt.runs drawings.
void EmitStageTimes(const Options& opt, const scene::Scene& scene) {
  std::vector<double> ingest, surface, tess, topo, mask, sil, form, vis, svg, png, inkOnly, total;
  for (int k = 0; k < opt.runs; ++k) {
    scene::DrawingJob job = scene::BuildDrawingJob(scene);
    Timer t;
    std::string svgText = lines::EncodeSvg(job.drawing.visible, {});
    double svgS = t.Lap();
    const terrain::Camera& cam = job.mesh.camera;
    Image ink = lines::RasterizePreview(job.drawing.visible, cam);
    double inkS = t.Lap();
    std::string pngBytes = EncodePng(ink);
    double pngS = inkS + t.Lap();
    inkOnly.push_back(inkS);
    ingest.push_back(job.mesh.times.ingest);
    surface.push_back(job.mesh.times.surface);
    tess.push_back(job.mesh.times.tessellation);
    topo.push_back(job.mesh.times.topology);
    mask.push_back(job.drawing.times.mask);
    sil.push_back(job.drawing.times.silhouettes);
    form.push_back(job.drawing.times.formLines);
    vis.push_back(job.drawing.times.visibility);
    svg.push_back(svgS);
    png.push_back(pngS);
    total.push_back(job.mesh.times.Total() + job.drawing.times.Total() + svgS + pngS);
  }
  Table stages({"stage", "median ms"});
  const std::pair<const char*, std::vector<double>*> rows[] = {{"ingest", &ingest},
                                                               {"surface", &surface},
                                                               {"tessellation", &tess},
                                                               {"topology", &topo},
                                                               {"mask", &mask},
                                                               {"silhouettes", &sil},
                                                               {"form lines", &form},
                                                               {"visibility", &vis},
                                                               {"svg", &svg},
                                                               {"png", &png},
                                                               {"  of which ink raster", &inkOnly},
                                                               {"DEM to SVG and PNG", &total}};
  for (const auto& [name, v] : rows) stages.Add({name, Ms(*v)});
  Emit(opt, "render_stages",
       "Figure 13 at 1600 x 1000, DEM to SVG and PNG (median of " + std::to_string(opt.runs) + ")",
       stages);
}

// The page length of the candidate strokes in front of the camera.
double CandidateLengthMm(const lines::StrokeSet& candidates, const terrain::Camera& cam) {
  double candidateMm = 0.0;
  for (const lines::StrokeSet::Stroke& s : candidates.strokes)
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i) {
      terrain::ScreenPoint a = cam.Project(candidates.world[i]),
                           b = cam.Project(candidates.world[i + 1]);
      if (a.depth > cam.nearM() && b.depth > cam.nearM())
        candidateMm += glm::length(b.px - a.px) * cam.mmPerPx();
    }
  return candidateMm;
}

// Mask resolution against visibility over drawing `last`: 4x supersampling is the reference.
void EmitMaskResolution(const Options& opt, const scene::Scene& scene,
                        const scene::DrawingJob& last) {
  const terrain::Camera& cam = last.mesh.camera;
  lines::VisibilityMask ref(mesh::RasterizeDepth(last.mesh.mesh, cam, 4), cam,
                            scene.mask.depthTolerance);
  const double candidateMm = CandidateLengthMm(last.drawing.candidates, cam);
  Table t({"supersample", "mask ms", "visibility ms", "visible length mm", "differing from 4x mm",
           "differing share"});
  for (int ss : {1, 2, 4}) {
    std::vector<double> maskS, visS;
    lines::StrokeSet visible;
    for (int k = 0; k < opt.runs; ++k) {
      Timer timer;
      lines::VisibilityMask m(mesh::RasterizeDepth(last.mesh.mesh, cam, ss), cam,
                              scene.mask.depthTolerance);
      maskS.push_back(timer.Lap());
      visible = lines::ClipToVisible(last.drawing.candidates, m, cam);
      visS.push_back(timer.Lap());
    }
    lines::VisibilityMask m(mesh::RasterizeDepth(last.mesh.mesh, cam, ss), cam,
                            scene.mask.depthTolerance);
    std::array<double, lines::kStrokeClassCount> len = lines::PageLengthMm(visible);
    double d = ss == 4 ? 0.0 : DifferingLengthMm(last.drawing.candidates, m, ref, cam);
    t.Add({std::to_string(ss) + "x", Ms(maskS), Ms(visS), Fixed(len[0] + len[1], 0), Fixed(d, 1),
           Fixed(d / candidateMm, 5)});
  }
  Emit(opt, "mask_resolution",
       "Mask resolution against visibility, Figure 13 at 1600 x 1000 (candidate strokes " +
           Fixed(candidateMm, 0) + " mm; median of " + std::to_string(opt.runs) + ")",
       t);
  EmitChart(opt, "mask_resolution", "Figure 13: visibility error against the mask's time");
}

}  // namespace

void BenchRender(const Options& opt) {
  std::string scenePath = std::string(PENRELIEF_SOURCE_DIR) + "/scenes/fig13.toml";
  scene::Scene scene = scene::LoadScene(scenePath);
  scene.view.widthPx = 1600;
  scene.view.heightPx = 1000;
  EmitCommandLine(opt);  // first, while this process is small (see RunPenrelief)
  const scene::DrawingJob last = scene::BuildDrawingJob(scene);
  EmitStageTimes(opt, scene);
  EmitMaskResolution(opt, scene, last);
}

void BenchFigures(const Options& opt) {
  // The paper's Figures 13-17 (Table 1), at 800 x 500 px: which visible
  // drainage edges are drawn on gentle and steep slopes, and the mean line
  // weight (drawn width over drainage length) on slopes facing azimuth 250
  // (Table 1's light for Figures 13-16) and facing 70 (Figure 17's), each
  // edge classified by its own slope and downhill direction.
  Table t({"figure", "MW pt", "SW", "light az", "drawn edges", "drawn on gentle (<15 deg)",
           "drawn on steep (>35 deg)", "weight facing 250 (pt)", "weight facing 70 (pt)",
           "time ms"});
  std::string pictures;
  for (int fig = 13; fig <= 17; ++fig) {
    std::string name = "fig" + std::to_string(fig);
    scene::Scene scene =
        scene::LoadScene(std::string(PENRELIEF_SOURCE_DIR) + "/scenes/" + name + ".toml");
    scene.view.widthPx = 800;
    scene.view.heightPx = 500;
    Timer timer;
    scene::DrawingJob job = scene::BuildDrawingJob(scene);
    double seconds = timer.Lap();
    lines::StyleParams all = scene.style;
    all.minWidthPt = 0.0;
    lines::StrokeDrawing every =
        lines::DrawStrokes(job.mesh.mesh, job.mesh.camera, all, scene.mask);
    size_t edges = 0, drawn = 0, gentle = 0, gentleDrawn = 0, steep = 0, steepDrawn = 0;
    double inkToward = 0, inkAway = 0, lenToward = 0, lenAway = 0;
    const double kDeg = 180.0 / std::numbers::pi;
    for (const auto& st : every.visible.strokes) {
      if (st.cls != lines::StrokeClass::FormLine) continue;
      for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i) {
        glm::dvec3 a = every.visible.world[i], b = every.visible.world[i + 1];
        double run = glm::length(glm::dvec2(b - a));
        if (run <= 0) continue;
        double slope = std::atan2(a.z - b.z, run) * kDeg;
        double w = every.visible.widthPt[i];
        bool isDrawn = w >= scene.style.minWidthPt;
        ++edges;
        drawn += isDrawn;
        if (slope < 15) ++gentle, gentleDrawn += isDrawn;
        if (slope > 35) ++steep, steepDrawn += isDrawn;
        // Downhill direction, clockwise from north: the slope faces that way.
        double aspect = std::atan2(b.x - a.x, b.y - a.y) * kDeg;
        double towards = std::cos((aspect - 250.0) / kDeg);
        double ink = isDrawn ? w * run : 0.0;
        (towards > 0 ? inkToward : inkAway) += ink;
        (towards > 0 ? lenToward : lenAway) += run;
      }
    }
    auto share = [](size_t a, size_t b) {
      return Fixed(b ? static_cast<double>(a) / static_cast<double>(b) : 0.0, 3);
    };
    t.Add({name, Fixed(scene.style.maxWidthPt, 0), Fixed(scene.style.slopeWeight, 1),
           Fixed(scene.style.lightAzimuthDeg, 0), share(drawn, edges), share(gentleDrawn, gentle),
           share(steepDrawn, steep), Fixed(lenToward > 0 ? inkToward / lenToward : 0.0, 2),
           Fixed(lenAway > 0 ? inkAway / lenAway : 0.0, 2), Fixed(1e3 * seconds, 0)});
    if (!opt.out.empty()) {
      WriteFileAtomic(opt.out + "/" + name + ".png",
                      EncodePng(lines::RasterizePreview(job.drawing.visible, job.mesh.camera)));
      pictures += "![Figure " + std::to_string(fig) + "](" + name + ".png)\n";
    }
  }
  Emit(opt, "figures", "The paper's Figures 13-17 at 800 x 500 px: where the line weight goes", t);
  opt.page->body += pictures + "\n";
}

}  // namespace penrelief::bench
