// penrelief_compare_drawings OLD.svg NEW.svg: the Figure 13 golden test's
// comparison (tests/support/drawing_compare.h) of any two drawings, read as
// the toolpath reads an SVG. Prints a Markdown table of each layer's length
// and ink and the share of each drawing within 0.25 mm of the other; exits 0
// when both shares reach 98%, 1 when not, 2 on a file it cannot read.
#include <algorithm>
#include <cstdio>
#include <set>
#include <string>

#include "core/error.h"
#include "tests/support/drawing_compare.h"
#include "toolpath/svg_input.h"

namespace {

std::string Change(double before, double after) {
  if (before <= 0.0) return "-";
  char s[32];
  std::snprintf(s, sizeof s, "%+.1f%%", 100.0 * (after / before - 1.0));
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace penrelief;
  if (argc != 3) {
    std::fprintf(stderr, "usage: penrelief_compare_drawings OLD.svg NEW.svg\n");
    return 2;
  }
  toolpath::Drawing before, after;
  try {
    before = toolpath::ReadSvgDrawing(argv[1]);
    after = toolpath::ReadSvgDrawing(argv[2]);
  } catch (const Error& e) {
    std::fprintf(stderr, "penrelief_compare_drawings: %s\n", e.what());
    return 2;
  }
  std::set<std::string> layers(before.layers.begin(), before.layers.end());
  layers.insert(after.layers.begin(), after.layers.end());
  std::printf("| layer | length old mm | length new mm | change | ink change |\n");
  std::printf("|---|---:|---:|---:|---:|\n");
  for (const std::string& layer : layers) {
    const double lo = test::LayerLengthMm(before, layer), ln = test::LayerLengthMm(after, layer);
    std::printf("| %s | %.0f | %.0f | %s | %s |\n", layer.c_str(), lo, ln, Change(lo, ln).c_str(),
                Change(test::LayerInkMm2(before, layer), test::LayerInkMm2(after, layer)).c_str());
  }
  const std::vector<glm::dvec2> so = test::DrawingSamples(before), sn = test::DrawingSamples(after);
  const double oldNearNew = test::MatchedShare(so, sn), newNearOld = test::MatchedShare(sn, so);
  std::printf("old within %.2f mm of new: %.1f%%; new within %.2f mm of old: %.1f%%\n",
              test::kCompareNearMm, 100.0 * oldNearNew, test::kCompareNearMm, 100.0 * newNearOld);
  return std::min(oldNearNew, newNearOld) >= test::kMatchedShare ? 0 : 1;
}
