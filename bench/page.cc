// A bench's page: its tables as Markdown and CSV, and its charts, drawn by
// gnuplot from those CSV files with the scripts in bench/charts/.
#include "bench/page.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/atomic_file.h"

namespace penrelief::bench {

void Emit(const Options& opt, const std::string& name, const std::string& heading, const Table& t) {
  std::printf("\n## %s\n\n%s", heading.c_str(), t.Markdown().c_str());
  std::fflush(stdout);
  opt.page->body += "## " + heading + "\n\n" + t.Markdown() + "\n";
  if (!opt.out.empty()) WriteFileAtomic(opt.out + "/" + name + ".csv", t.Csv());
}

namespace {

// Runs gnuplot on the chart's script with its CSV and PNG paths; false when
// gnuplot is missing or fails (it says why on stderr).
bool RunGnuplot(const std::string& script, const std::string& csv, const std::string& png) {
  const std::string vars = "charts='" + std::filesystem::path(script).parent_path().string() +
                           "'; csv='" + csv + "'; png='" + png + "'";
  pid_t pid = fork();
  if (pid == 0) {
    execlp("gnuplot", "gnuplot", "-e", vars.c_str(), script.c_str(), static_cast<char*>(nullptr));
    std::fprintf(stderr, "penrelief_bench: cannot run gnuplot (apt-get install gnuplot-nox)\n");
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace

void EmitChart(const Options& opt, const std::string& name, const std::string& caption) {
  if (opt.out.empty()) return;
  const std::string script = std::string(PENRELIEF_SOURCE_DIR) + "/bench/charts/" + name + ".gp";
  const std::string png = opt.out + "/" + name + ".png";
  const std::string partial = png + ".partial";
  if (!RunGnuplot(script, opt.out + "/" + name + ".csv", partial)) {
    std::remove(partial.c_str());
    std::fprintf(stderr, "penrelief_bench: %s not drawn\n", png.c_str());
    return;
  }
  std::filesystem::rename(partial, png);
  opt.page->body += "![" + caption + "](" + name + ".png)\n\n";
}

std::string MachineLine() {
  std::ifstream cpuinfo("/proc/cpuinfo"), meminfo("/proc/meminfo");
  std::string line, model = "an unknown CPU";
  while (std::getline(cpuinfo, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  double memKb = 0;
  while (std::getline(meminfo, line))
    if (line.rfind("MemTotal:", 0) == 0) memKb = std::stod(line.substr(9));
  return model + ", " + std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) + " logical CPUs, " +
         Fixed(memKb / (1024.0 * 1024.0), 0) + " GiB";
}

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one;
  return in >> one ? one : "unknown";
}

void WritePage(const Options& opt, const PageHeader& h) {
  std::string text = "# " + h.title +
                     "\n\n<!-- Written by penrelief_bench (bench/); `./dev.sh bench` rewrites "
                     "every page here. -->\n\n" +
                     h.what + "\n\n`penrelief_bench --only " + h.name + " --runs " +
                     std::to_string(opt.runs) + "` on " + MachineLine() +
                     "; load average (1 min) " + h.loadBefore + " at the start, " + LoadAverage() +
                     " at the end.\n\n" + opt.page->body;
  while (text.size() > 1 && text[text.size() - 1] == '\n' && text[text.size() - 2] == '\n')
    text.pop_back();
  WriteFileAtomic(opt.out + "/" + h.name + ".md", text);
}

}  // namespace penrelief::bench
