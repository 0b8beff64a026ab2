#include "render/stroke_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/json.h"
#include "render/camera.h"

namespace penrelief {
namespace {

// Fixed decimals with trailing zeros (and a bare point) removed; "-0" becomes "0".
void AppendNumber(std::string& out, double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  out += s;
}

std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

}  // namespace

std::string EncodeSvg(const StrokeSet& strokes, const SvgParams& params) {
  std::string out;
  out.reserve(64 + strokes.page.size() * 18);
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out +=
      "<svg xmlns=\"http://www.w3.org/2000/svg\" "
      "xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\" width=\"";
  AppendNumber(out, strokes.pageWidthMm, 3);
  out += "mm\" height=\"";
  AppendNumber(out, strokes.pageHeightMm, 3);
  out += "mm\" viewBox=\"0 0 ";
  AppendNumber(out, strokes.pageWidthMm, 3);
  out += " ";
  AppendNumber(out, strokes.pageHeightMm, 3);
  out += "\">\n";
  if (!params.title.empty()) out += "<title>" + XmlEscape(params.title) + "</title>\n";
  const double step = params.widthStepPt > 0 ? params.widthStepPt : 0.25;
  for (StrokeClass cls : {StrokeClass::FormLine, StrokeClass::Silhouette}) {
    std::string name = StrokeClassName(cls);
    out += "<g inkscape:groupmode=\"layer\" inkscape:label=\"" + name + "\" id=\"layer-" + name +
           "\" fill=\"none\" stroke=\"#000\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n";
    if (!strokes.HasPage()) {
      out += "</g>\n";
      continue;
    }
    for (const StrokeSet::Stroke& s : strokes.strokes) {
      if (s.cls != cls || s.count < 2) continue;
      // Runs of segments with the same quantized width become one polyline each.
      auto segWidth = [&](uint32_t i) {
        double w = 0.5 * (strokes.widthPt[i] + strokes.widthPt[i + 1]);
        return std::max(1.0, std::round(w / step)) * step;
      };
      uint32_t i = s.first, end = s.first + s.count - 1;
      while (i < end) {
        double w = segWidth(i);
        uint32_t j = i + 1;
        while (j < end && segWidth(j) == w) ++j;
        out += "<polyline stroke-width=\"";
        AppendNumber(out, w * kMmPerPt, 4);
        out += "\" points=\"";
        for (uint32_t k = i; k <= j; ++k) {
          if (k > i) out += ' ';
          AppendNumber(out, strokes.page[k].x, 3);
          out += ',';
          AppendNumber(out, strokes.page[k].y, 3);
        }
        out += "\"/>\n";
        i = j;
      }
    }
    out += "</g>\n";
  }
  out += "</svg>\n";
  return out;
}

std::string EncodeStrokesJson(const StrokeSet& strokes) {
  JsonWriter w;
  w.BeginObject();
  w.Key("page_mm")
      .BeginArray()
      .Number(strokes.pageWidthMm, 3)
      .Number(strokes.pageHeightMm, 3)
      .EndArray();
  w.Key("width_unit").String("pt");
  w.Key("strokes").BeginArray();
  if (strokes.HasPage()) {
    for (const StrokeSet::Stroke& s : strokes.strokes) {
      w.BeginObject();
      w.Key("class").String(StrokeClassName(s.cls));
      w.Key("points").BeginArray();
      for (uint32_t k = s.first; k < s.first + s.count; ++k)
        w.BeginArray()
            .Number(strokes.page[k].x, 3)
            .Number(strokes.page[k].y, 3)
            .Number(strokes.widthPt[k], 3)
            .EndArray();
      w.EndArray();
      w.EndObject();
    }
  }
  w.EndArray();
  w.EndObject();
  return w.str();
}

Image RasterizeInk(const StrokeSet& strokes, int widthPx, int heightPx, double pxPerMm) {
  Image img(widthPx, heightPx, 1, 255);
  if (!strokes.HasPage()) return img;
  std::vector<float> cover(static_cast<size_t>(widthPx) * heightPx, 0.0f);
  const double pxPerPt = kMmPerPt * pxPerMm;
  for (const StrokeSet::Stroke& s : strokes.strokes) {
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i) {
      glm::dvec2 a = strokes.page[i] * pxPerMm, b = strokes.page[i + 1] * pxPerMm;
      double ra = 0.5 * strokes.widthPt[i] * pxPerPt, rb = 0.5 * strokes.widthPt[i + 1] * pxPerPt;
      double rmax = std::max(ra, rb) + 1.0;
      int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x, b.x) - rmax)));
      int x1 = std::min(widthPx - 1, static_cast<int>(std::ceil(std::max(a.x, b.x) + rmax)));
      int y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y, b.y) - rmax)));
      int y1 = std::min(heightPx - 1, static_cast<int>(std::ceil(std::max(a.y, b.y) + rmax)));
      glm::dvec2 ab = b - a;
      double len2 = glm::dot(ab, ab);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          glm::dvec2 q(x + 0.5, y + 0.5);
          double t = len2 > 0 ? std::clamp(glm::dot(q - a, ab) / len2, 0.0, 1.0) : 0.0;
          double d = glm::length(q - (a + ab * t));
          double r = ra + (rb - ra) * t;
          double c = std::clamp(r - d + 0.5, 0.0, 1.0);
          float& cell = cover[static_cast<size_t>(y) * widthPx + x];
          cell = std::max(cell, static_cast<float>(c));
        }
    }
  }
  for (size_t k = 0; k < cover.size(); ++k)
    img.pixels[k] = static_cast<uint8_t>(std::lround(255.0 * (1.0 - cover[k])));
  return img;
}

}  // namespace penrelief
