// Dependency-free line-chart plotter for benchmark results (for example speed
// against error): draws series, axes, ticks, labels, a title and a legend into
// an 8-bit RGB image that EncodePng can write next to a benchmark's tables.
#pragma once

#include <string>
#include <vector>

#include "core/png_io.h"

namespace penrelief::bench {

// One line of the chart: points joined in the given order, each marked.
// Points whose x or y is not finite (or not positive on a log axis) are
// skipped and break the line there; extra values in the longer of x and y are
// ignored.
struct Series {
  std::string label;
  std::vector<double> x, y;
};

// What the chart shows and how big it is, in pixels.
struct ChartSpec {
  std::string title, xLabel, yLabel;
  bool logX = false, logY = false;  // log10 axes; non-positive values are skipped on a log axis
  int width = 900, height = 560;
};

// Draws a line chart with axes, ticks with numeric labels ("nice" 1-2-5 steps
// on linear axes, decades on log axes), axis labels, a title and a legend, each
// series in a distinct colour; returns a 3-channel RGB image on white.
Image PlotChart(const ChartSpec& spec, const std::vector<Series>& series);

}  // namespace penrelief::bench
