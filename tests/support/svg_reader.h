// A reader for the SVG that penrelief writes (tests only): layers and its
// paths, each a polyline.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace penrelief::test {

struct SvgPolyline {
  std::string layer;  // inkscape:label of the enclosing layer
  double widthMm = 0;
  std::vector<glm::dvec2> points;
};

struct SvgDrawing {
  std::string width, height;  // attributes as written, e.g. "564.444mm"
  std::vector<double> viewBox;
  std::vector<std::string> layers;
  std::vector<SvgPolyline> lines;
  bool layersAreInkscapeLayers = true;
};

// Parses penrelief's own SVG output; fails the current test on surprises.
SvgDrawing ParseSvg(const std::string& text);

// Total path length per layer label, millimetres.
double LayerLengthMm(const SvgDrawing& svg, const std::string& layer);

}  // namespace penrelief::test
