#include "tests/support/svg_reader.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>
#include <string_view>

#include "toolpath/svg_path.h"

namespace penrelief::test {
namespace {

std::string Attribute(const std::string& tag, const std::string& name) {
  std::string key = " " + name + "=\"";
  size_t p = tag.find(key);
  if (p == std::string::npos) return "";
  p += key.size();
  return tag.substr(p, tag.find('"', p) - p);
}

// The points of penrelief's path data: a move, then relative lines ("M x y
// l dx dy ..."), numbers read as SVG reads them (toolpath's scanner).
std::vector<glm::dvec2> PathPoints(std::string_view d) {
  toolpath::svg::Scanner in{d};
  std::vector<glm::dvec2> points;
  glm::dvec2 at(0.0), step;
  in.SkipSpace();
  if (in.Peek() != 'M') ADD_FAILURE() << "path data does not start with M: " << d.substr(0, 80);
  ++in.pos;
  if (!in.Number(at.x) || !in.Number(at.y)) ADD_FAILURE() << "no move: " << d.substr(0, 80);
  points.push_back(at);
  in.SkipSpace();
  if (in.Peek() != 'l') ADD_FAILURE() << "no relative line after the move: " << d.substr(0, 80);
  ++in.pos;
  while (!in.AtEnd()) {
    if (!in.Number(step.x) || !in.Number(step.y)) {
      ADD_FAILURE() << "path data: " << d.substr(0, 80);
      break;
    }
    points.push_back(at += step);
  }
  return points;
}

}  // namespace

SvgDrawing ParseSvg(const std::string& text) {
  SvgDrawing svg;
  std::string layer;
  size_t pos = 0;
  while ((pos = text.find('<', pos)) != std::string::npos) {
    size_t end = text.find('>', pos);
    if (end == std::string::npos) break;
    std::string tag = text.substr(pos, end - pos + 1);
    pos = end + 1;
    if (tag.rfind("<svg ", 0) == 0) {
      svg.width = Attribute(tag, "width");
      svg.height = Attribute(tag, "height");
      std::istringstream vb(Attribute(tag, "viewBox"));
      double v;
      while (vb >> v) svg.viewBox.push_back(v);
    } else if (tag.rfind("<g ", 0) == 0) {
      layer = Attribute(tag, "inkscape:label");
      svg.layers.push_back(layer);
      if (Attribute(tag, "inkscape:groupmode") != "layer") svg.layersAreInkscapeLayers = false;
    } else if (tag.rfind("<path ", 0) == 0) {
      SvgPolyline line;
      line.layer = layer;
      line.widthMm = std::atof(Attribute(tag, "stroke-width").c_str());
      line.points = PathPoints(Attribute(tag, "d"));
      EXPECT_GE(line.points.size(), 2u) << tag.substr(0, 80);
      svg.lines.push_back(std::move(line));
    } else if (tag.rfind("<polyline ", 0) == 0) {
      ADD_FAILURE() << "penrelief writes paths: " << tag.substr(0, 80);
    }
  }
  return svg;
}

double LayerLengthMm(const SvgDrawing& svg, const std::string& layer) {
  double len = 0;
  for (const SvgPolyline& l : svg.lines)
    if (l.layer == layer)
      for (size_t i = 1; i < l.points.size(); ++i)
        len += glm::length(l.points[i] - l.points[i - 1]);
  return len;
}

}  // namespace penrelief::test
