// The comparison a drawing that moves is judged by (the Figure 13 golden
// test's, and penrelief_compare_drawings'): per layer, total length and ink
// (length times width, which carries the width grading); over all layers,
// the share of each drawing, sampled every kCompareSampleMm, within
// kCompareNearMm of the other.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "toolpath/drawing.h"

namespace penrelief::test {

constexpr double kCompareSampleMm = 0.1;   // polylines are compared at points this far apart
constexpr double kCompareNearMm = 0.25;    // a sample matches when the other passes this close
constexpr double kMatchedShare = 0.98;     // of samples, each way, for a drawing to match
constexpr double kLengthTolerance = 0.02;  // relative, per layer

// A layer's total length (mm) and ink (mm^2); zero where the drawing lacks it.
double LayerLengthMm(const toolpath::Drawing& d, const std::string& layer);
double LayerInkMm2(const toolpath::Drawing& d, const std::string& layer);

// Points every kCompareSampleMm along every line.
std::vector<glm::dvec2> DrawingSamples(const toolpath::Drawing& d);

// Share of `from` within kCompareNearMm of some point of `to` (1 when `from` is empty).
double MatchedShare(const std::vector<glm::dvec2>& from, const std::vector<glm::dvec2>& to);

}  // namespace penrelief::test
