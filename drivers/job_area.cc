#include "drivers/job_area.h"

#include <cstdio>

#include "core/error.h"

namespace penrelief {

void CheckJobInArea(const GcodeJob& job, const MachineProfile& m) {
  constexpr double kTolMm = 1e-3;
  for (const JobLine& line : job.lines) {
    if (!line.makesBlock) continue;
    const double x = m.xSign * line.after.x, y = m.ySign * line.after.y;
    if (x >= -kTolMm && x <= m.areaWidthMm + kTolMm && y >= -kTolMm && y <= m.areaHeightMm + kTolMm)
      continue;
    char buf[160];
    std::snprintf(buf, sizeof buf, "(%.3f, %.3f) mm is outside the drawable area %g x %g mm of ",
                  line.after.x, line.after.y, m.areaWidthMm, m.areaHeightMm);
    ThrowData(job.path + ":" + std::to_string(line.fileLine) + ": '" + line.text + "' reaches " +
              buf + m.path);
  }
}

}  // namespace penrelief
