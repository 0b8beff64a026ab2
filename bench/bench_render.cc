// Drawing benchmarks: stage timings from DEM to SVG and PNG for Figure 13, and
// what the mask resolution does to visibility.
#include <cstdio>

#include "bench/bench.h"
#include "core/png_io.h"
#include "core/timer.h"
#include "render/pipeline.h"
#include "render/raster.h"
#include "render/stroke_io.h"

namespace penrelief::bench {
namespace {

std::string Ms(const std::vector<double>& seconds) {
  return Fixed(1e3 * Median(seconds), 1);
}

// Page length of candidate strokes whose visibility differs between two masks,
// sampled every quarter pixel.
double DifferingLengthMm(const StrokeSet& candidates, const VisibilityMask& a,
                         const VisibilityMask& b, const Camera& camera) {
  double differing = 0.0;
  for (const StrokeSet::Stroke& s : candidates.strokes)
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i) {
      glm::dvec3 p = candidates.world[i], q = candidates.world[i + 1];
      ScreenPoint sp = camera.Project(p), sq = camera.Project(q);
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

}  // namespace

void BenchRender(const Options& opt) {
  std::string scenePath = std::string(PENRELIEF_SOURCE_DIR) + "/scenes/fig13.toml";
  Scene scene = LoadScene(scenePath);
  scene.view.widthPx = 1600;
  scene.view.heightPx = 1000;

  // Stage timings, DEM to SVG and PNG.
  std::vector<double> ingest, surface, tess, topo, mask, sil, form, vis, svg, png, inkOnly, total;
  DrawingJob last = BuildDrawingJob(scene);
  for (int k = 0; k < opt.runs; ++k) {
    DrawingJob job = BuildDrawingJob(scene);
    Timer t;
    std::string svgText = EncodeSvg(job.drawing.visible, {});
    double svgS = t.Lap();
    const Camera& cam = job.mesh.camera;
    Image ink = RasterizeInk(job.drawing.visible, cam.width(), cam.height(), 1.0 / cam.mmPerPx());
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

  // Mask resolution against visibility: 4x supersampling is the reference.
  const Camera& cam = last.mesh.camera;
  VisibilityMask ref(RasterizeDepth(last.mesh.mesh, cam, 4), cam, scene.mask.depthTolerance);
  double candidateMm = 0.0;
  for (const StrokeSet::Stroke& s : last.drawing.candidates.strokes)
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i) {
      ScreenPoint a = cam.Project(last.drawing.candidates.world[i]),
                  b = cam.Project(last.drawing.candidates.world[i + 1]);
      if (a.depth > cam.nearM() && b.depth > cam.nearM())
        candidateMm += glm::length(b.px - a.px) * cam.mmPerPx();
    }
  Table t({"supersample", "mask ms", "visibility ms", "visible length mm", "differing from 4x mm",
           "differing share"});
  Series differ{"length differing from 4x (mm)", {}, {}};
  for (int ss : {1, 2, 4}) {
    std::vector<double> maskS, visS;
    StrokeSet visible;
    for (int k = 0; k < opt.runs; ++k) {
      Timer timer;
      VisibilityMask m(RasterizeDepth(last.mesh.mesh, cam, ss), cam, scene.mask.depthTolerance);
      maskS.push_back(timer.Lap());
      visible = ClipToVisible(last.drawing.candidates, m, cam);
      visS.push_back(timer.Lap());
    }
    VisibilityMask m(RasterizeDepth(last.mesh.mesh, cam, ss), cam, scene.mask.depthTolerance);
    std::array<double, kStrokeClassCount> len = PageLengthMm(visible);
    double d = ss == 4 ? 0.0 : DifferingLengthMm(last.drawing.candidates, m, ref, cam);
    t.Add({std::to_string(ss) + "x", Ms(maskS), Ms(visS), Fixed(len[0] + len[1], 0), Fixed(d, 1),
           Fixed(d / candidateMm, 5)});
    differ.x.push_back(1e3 * (Median(maskS) + Median(visS)));
    differ.y.push_back(std::max(d, 1e-3));
  }
  Emit(opt, "mask_resolution",
       "Mask resolution against visibility, Figure 13 at 1600 x 1000 (candidate strokes " +
           Fixed(candidateMm, 0) + " mm; median of " + std::to_string(opt.runs) + ")",
       t);
  EmitPlot(opt, "mask_resolution",
           {"Figure 13: visibility error against mask time",
            "mask + visibility time (ms), 1x 2x 4x", "length differing from 4x (mm)", false, true},
           {differ});
}

}  // namespace penrelief::bench
