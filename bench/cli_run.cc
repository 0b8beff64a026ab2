#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include "bench/bench.h"
#include "core/timer.h"

namespace penrelief::bench {

CliRun RunPenrelief(const std::vector<std::string>& args) {
  std::vector<std::string> all = {PENRELIEF_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  const double start = SteadySeconds();
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr)) _exit(126);
    execv(PENRELIEF_BINARY, argv.data());
    _exit(127);
  }
  CliRun run;
  if (pid < 0) return run;
  int status = 0;
  struct rusage ru {};
  wait4(pid, &status, 0, &ru);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return run;
  run.seconds = SteadySeconds() - start;
  run.peakMb = static_cast<double>(ru.ru_maxrss) / 1024.0;
  return run;
}

}  // namespace penrelief::bench
