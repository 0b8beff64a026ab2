// Far-field benchmark (issue 13): views over whole DEMs, without a cropping
// extent. For each, DEM to SVG at 1600 x 1000 in-process (median of --runs),
// peak resident memory, facets per covered pixel and the tessellation's
// screen error. Each view runs in a fresh process of its own (this binary,
// run again with --farfield-child), so its peak RSS is its own and no thread
// pool of the benches before it is missing there, as it would be after a bare
// fork; one render alone runs in another (later runs in a process also hold
// the large-array cache the first one left).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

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
  double peakMb = -1.0;  // the process's own high-water RSS; negative: it failed
};

// `runs` timed DEM-to-SVG renders, then the measurements (runs 0: one render alone).
FarFieldResult MeasureView(const scene::Scene& scene, int runs) {
  std::vector<double> seconds;
  for (int k = 0; k < std::max(runs, 1); ++k) {
    Timer timer;
    scene::DrawingJob job = scene::BuildDrawingJob(scene);
    std::string svg = lines::EncodeSvg(job.drawing.visible, {});
    seconds.push_back(timer.Lap());
  }
  FarFieldResult r;
  r.medianSeconds = Median(seconds);
  if (runs == 0) return r;
  scene::MeshJob job = scene::BuildMeshJob(scene);
  mesh::ViewMeasure m = mesh::MeasureMeshInView(
      job.mesh, job.terrain.surface ? &*job.terrain.surface : nullptr, job.camera);
  r.facets = static_cast<double>(m.facets);
  r.coveredPixels = static_cast<double>(m.coveredPixels);
  r.maxErrorPx = m.seenError.maxPx;
  return r;
}

// VmHWM of /proc/self/status in MB: the peak RSS of this process's own image.
double PeakRssMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return -1.0;
}

// Runs this binary again as `--farfield-child SCENE RUNS` and reads the
// result line it prints.
FarFieldResult RunChild(const std::string& scenePath, int runs) {
  std::fflush(stdout);
  int fd[2];
  if (pipe(fd) != 0) ThrowData("penrelief_bench: pipe failed");
  const std::string runsText = std::to_string(runs);
  pid_t pid = fork();
  if (pid == 0) {
    dup2(fd[1], STDOUT_FILENO);
    close(fd[0]);
    close(fd[1]);
    execl("/proc/self/exe", "penrelief_bench", "--farfield-child", scenePath.c_str(),
          runsText.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fd[1]);
  std::string text;
  char buf[256];
  for (ssize_t n; (n = read(fd[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<size_t>(n));
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  FarFieldResult r;
  std::istringstream in(text);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 ||
      !(in >> r.medianSeconds >> r.facets >> r.coveredPixels >> r.maxErrorPx >> r.peakMb))
    r.peakMb = -1.0;
  return r;
}

}  // namespace

int FarFieldChild(const std::string& scenePath, int runs) {
  try {
    FarFieldResult r = MeasureView(scene::LoadScene(scenePath), runs);
    std::printf("%.17g %.17g %.17g %.17g %.17g\n", r.medianSeconds, r.facets, r.coveredPixels,
                r.maxErrorPx, PeakRssMb());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "penrelief_bench: %s: %s\n", scenePath.c_str(), e.what());
    return 1;
  }
}

void BenchFarField(const Options& opt) {
  const std::string dir = std::string(PENRELIEF_SOURCE_DIR) + "/bench/scenes/";
  Table t({"view", "DEM to SVG s (median)", "peak RSS MB (runs + measuring)",
           "peak RSS MB (one render)", "facets", "covered px", "facets / covered px",
           "max screen error px"});
  for (const char* name : {"zion_whole", "n57e011_across", "mongon_across"}) {
    const std::string path = dir + name + ".toml";
    const FarFieldResult one = RunChild(path, 0);
    const FarFieldResult r = RunChild(path, opt.runs);
    if (r.peakMb < 0) {
      t.Add({name, "failed", "", "", "", "", "", ""});
      continue;
    }
    t.Add({name, Fixed(r.medianSeconds, 3), Fixed(r.peakMb, 0),
           one.peakMb < 0 ? "failed" : Fixed(one.peakMb, 0), Fixed(r.facets, 0),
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
