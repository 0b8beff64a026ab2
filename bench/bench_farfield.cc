// Far-field benchmark (issue 13): views over whole DEMs, without a cropping
// extent. For each, DEM to SVG at 1600 x 1000 in-process (median of --runs),
// peak resident memory, facets per covered pixel and the tessellation's
// screen error. Each view runs in a child process, so its peak RSS is its own;
// one render alone runs in another (later runs in a process also hold the
// large-array cache the first one left).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include "bench/bench.h"
#include "core/error.h"
#include "core/timer.h"
#include "render/lines/stroke_io.h"
#include "render/mesh/mesh_metrics.h"
#include "render/mesh/raster.h"
#include "render/scene/pipeline.h"

namespace penrelief::bench {
namespace {

struct FarFieldResult {
  double medianSeconds = 0.0;
  double facets = 0.0;
  double coveredPixels = 0.0;
  double maxErrorPx = 0.0;
};

// Runs in the child: `runs` timed DEM-to-SVG renders, then the measurements.
FarFieldResult MeasureView(const scene::Scene& scene, int runs) {
  std::vector<double> seconds;
  for (int k = 0; k < runs; ++k) {
    Timer timer;
    scene::DrawingJob job = scene::BuildDrawingJob(scene);
    std::string svg = lines::EncodeSvg(job.drawing.visible, {});
    seconds.push_back(timer.Lap());
  }
  scene::MeshJob job = scene::BuildMeshJob(scene);
  mesh::ViewMeasure m = mesh::MeasureMeshInView(
      job.mesh, job.terrain.surface ? &*job.terrain.surface : nullptr, job.camera);
  FarFieldResult r;
  r.medianSeconds = Median(seconds);
  r.facets = static_cast<double>(m.facets);
  r.coveredPixels = static_cast<double>(m.coveredPixels);
  r.maxErrorPx = m.seenError.maxPx;
  return r;
}

// Peak RSS in MB of one DEM-to-SVG render in a child of its own (what one
// `penrelief render` holds); negative when it failed.
double OneRenderPeakMb(const scene::Scene& scene) {
  std::fflush(stdout);
  pid_t pid = fork();
  if (pid == 0) {
    int rc = 0;
    try {
      scene::DrawingJob job = scene::BuildDrawingJob(scene);
      std::string svg = lines::EncodeSvg(job.drawing.visible, {});
    } catch (const Error&) {
      rc = 1;
    }
    _exit(rc);
  }
  int status = 0;
  struct rusage ru {};
  wait4(pid, &status, 0, &ru);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1.0;
  return ru.ru_maxrss / 1024.0;
}

}  // namespace

void BenchFarField(const Options& opt) {
  const std::string dir = std::string(PENRELIEF_SOURCE_DIR) + "/bench/scenes/";
  Table t({"view", "DEM to SVG s (median)", "peak RSS MB (runs + measuring)",
           "peak RSS MB (one render)", "facets", "covered px", "facets / covered px",
           "max screen error px"});
  for (const char* name : {"zion_whole", "n57e011_across", "mongon_across"}) {
    scene::Scene scene = scene::LoadScene(dir + name + ".toml");
    const double onePeak = OneRenderPeakMb(scene);
    std::fflush(stdout);
    int fd[2];
    if (pipe(fd) != 0) ThrowData("penrelief_bench: pipe failed");
    pid_t pid = fork();
    if (pid == 0) {
      close(fd[0]);
      FarFieldResult r;
      int rc = 0;
      try {
        r = MeasureView(scene, opt.runs);
      } catch (const Error& e) {
        std::fprintf(stderr, "penrelief_bench: %s: %s\n", name, e.what());
        rc = 1;
      }
      ssize_t n = write(fd[1], &r, sizeof r);
      _exit(rc == 0 && n == static_cast<ssize_t>(sizeof r) ? 0 : 1);
    }
    close(fd[1]);
    FarFieldResult r;
    ssize_t n = read(fd[0], &r, sizeof r);
    close(fd[0]);
    int status = 0;
    struct rusage ru {};
    wait4(pid, &status, 0, &ru);
    if (n != static_cast<ssize_t>(sizeof r) || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      t.Add({name, "failed", "", "", "", "", "", ""});
      continue;
    }
    t.Add({name, Fixed(r.medianSeconds, 3), Fixed(ru.ru_maxrss / 1024.0, 0),
           onePeak < 0 ? "failed" : Fixed(onePeak, 0), Fixed(r.facets, 0),
           Fixed(r.coveredPixels, 0), Fixed(r.facets / std::max(1.0, r.coveredPixels), 2),
           Fixed(r.maxErrorPx, 3)});
  }
  Emit(opt, "farfield",
       "Far field: whole-DEM views at 1600 x 1000, DEM to SVG in-process (median of " +
           std::to_string(opt.runs) + "), targets 1 s, 400 MB, 1.2 facets per covered pixel, " +
           "0.5 px",
       t);
}

}  // namespace penrelief::bench
