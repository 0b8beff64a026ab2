#include "render/lines/stroke_io.h"

#include "core/format.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string_view>

#include "core/big_vector.h"
#include "core/color.h"
#include "core/json.h"
#include "core/parallel.h"
#include "render/terrain/camera.h"

namespace penrelief::lines {
namespace {

// Fixed decimals with trailing zeros (and a bare point) removed; "-0" becomes
// "0". Integer arithmetic into a local buffer: this runs once per coordinate
// of large drawings (std::to_chars for doubles was 2.4 times slower here).
void AppendNumber(std::string& out, double v, int decimals) {
  static constexpr int64_t kScale[] = {1, 10, 100, 1000, 10000, 100000, 1000000};
  decimals = std::clamp(decimals, 0, 6);
  int64_t q = std::llround(v * static_cast<double>(kScale[decimals]));
  char buf[32];
  char* p = buf + sizeof buf;  // digits are written backwards from the end
  bool negative = q < 0;
  uint64_t u = negative ? static_cast<uint64_t>(-q) : static_cast<uint64_t>(q);
  int digits = decimals;
  while (digits > 0 && u % 10 == 0) {  // trailing zeros of the fraction go
    u /= 10;
    --digits;
  }
  for (int k = 0; k < digits; ++k) {
    *--p = static_cast<char>('0' + u % 10);
    u /= 10;
  }
  if (digits > 0) *--p = '.';
  do {
    *--p = static_cast<char>('0' + u % 10);
    u /= 10;
  } while (u > 0);
  if (negative && !(p[0] == '0' && p + 1 == buf + sizeof buf)) *--p = '-';
  out.append(p, static_cast<size_t>(buf + sizeof buf - p));
}

}  // namespace

namespace {

// The polylines of class `cls` among strokes first..end - 1: runs of
// segments with the same quantized width, one each.
void AppendClass(std::string& out, const StrokeSet& strokes, StrokeClass cls, double step,
                 size_t first, size_t end) {
  auto segWidth = [&](uint32_t i) {
    return std::max(1.0, std::round(strokes.widthPt[i] / step)) * step;
  };
  for (size_t si = first; si < end; ++si) {
    const StrokeSet::Stroke& s = strokes.strokes[si];
    if (s.cls != cls || s.count < 2) continue;
    uint32_t i = s.first, last = s.first + s.count - 1;
    while (i < last) {
      double w = segWidth(i);
      uint32_t j = i + 1;
      while (j < last && segWidth(j) == w) ++j;
      out += "<polyline stroke-width=\"";
      AppendNumber(out, w * terrain::kMmPerPt, 4);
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
}

// Room for the text of `points` points (two coordinates, about 20 bytes) in
// `strokes` polylines, so it is never copied while it grows.
void ReserveText(std::string& text, size_t points, size_t strokes) {
  text.reserve(512 + points * 22 + strokes * 96);
  AdviseHugePages(text.data(), text.capacity());
}

// Each class's polylines, in runs of strokes with about equal points
// encoded on the stage's threads: polylines[run][class], joined in run order
// they are the text one pass would write.
using ClassTexts = std::vector<PerThread<std::array<std::string, kStrokeClassCount>>>;
ClassTexts EncodeClasses(const StrokeSet& strokes, double step) {
  if (!strokes.HasPage()) return {};
  // Below this many points a thread costs more than it saves.
  const std::vector<size_t> cut =
      StrokeRuns(strokes, size_t{1} << 15, static_cast<size_t>(StageThreads()));
  const size_t runs = cut.size() - 1;
  ClassTexts texts(runs);
  ForEachChunk(runs, static_cast<int>(runs), [&](size_t k, size_t, size_t) {
    const size_t first = cut[k], end = cut[k + 1];
    std::array<size_t, kStrokeClassCount> points{}, count{};
    for (size_t si = first; si < end; ++si) {
      points[static_cast<int>(strokes.strokes[si].cls)] += strokes.strokes[si].count;
      ++count[static_cast<int>(strokes.strokes[si].cls)];
    }
    for (int c = 0; c < kStrokeClassCount; ++c) {
      if (count[c] == 0) continue;
      ReserveText(texts[k].value[c], points[c], count[c]);
      AppendClass(texts[k].value[c], strokes, static_cast<StrokeClass>(c), step, first, end);
    }
  });
  return texts;
}

// The SVG as pieces in order: small text is appended to the last piece, a
// run's polylines become pieces of their own (moved where a class is used
// once, as it is unless pens share a class).
class Pieces {
 public:
  Pieces() : parts_(1) {}
  std::string& tail() { return parts_.back(); }
  Pieces& operator+=(std::string_view text) {
    parts_.back() += text;
    return *this;
  }
  void Add(ClassTexts& texts, StrokeClass cls, bool last) {
    for (auto& run : texts) {
      std::string& text = run.value[static_cast<int>(cls)];
      if (text.empty()) continue;
      parts_.push_back(last ? std::move(text) : text);
      parts_.emplace_back();
    }
  }
  std::vector<std::string> Take() { return std::move(parts_); }

 private:
  std::vector<std::string> parts_;
};

bool HasClass(const StrokeSet& strokes, StrokeClass cls) {
  return std::any_of(strokes.strokes.begin(), strokes.strokes.end(),
                     [cls](const auto& s) { return s.cls == cls; });
}

// Bottom to top: form lines, skeletal lines, rivers, silhouettes.
constexpr StrokeClass kLayerOrder[] = {StrokeClass::FormLine, StrokeClass::Skeleton,
                                       StrokeClass::Water, StrokeClass::Silhouette};

}  // namespace

std::vector<std::string> EncodeSvgPieces(const StrokeSet& strokes, const SvgParams& params) {
  const double step = params.widthStepPt > 0 ? params.widthStepPt : 0.25;
  ClassTexts texts = EncodeClasses(strokes, step);
  // How many more times each class is written (pens may share one).
  std::array<int, kStrokeClassCount> uses{};
  for (const SvgPen& pen : params.pens)
    for (int c = 0; c < kStrokeClassCount; ++c)
      uses[c] += static_cast<int>((pen.classes >> c) & 1u);
  auto add = [&](Pieces& out, StrokeClass cls) {
    int& left = uses[static_cast<int>(cls)];
    out.Add(texts, cls, --left <= 0);
  };
  Pieces out;
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out +=
      "<svg xmlns=\"http://www.w3.org/2000/svg\" "
      "xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\" width=\"";
  AppendNumber(out.tail(), strokes.pageWidthMm, 3);
  out += "mm\" height=\"";
  AppendNumber(out.tail(), strokes.pageHeightMm, 3);
  out += "mm\" viewBox=\"0 0 ";
  AppendNumber(out.tail(), strokes.pageWidthMm, 3);
  out += " ";
  AppendNumber(out.tail(), strokes.pageHeightMm, 3);
  out += "\">\n";
  if (!params.title.empty()) out += "<title>" + XmlEscape(params.title) + "</title>\n";
  const char* kStyle = "fill=\"none\" stroke-linecap=\"round\" stroke-linejoin=\"round\"";
  if (params.pens.empty()) {
    // The skeleton and water layers only where there are such lines.
    for (StrokeClass cls : kLayerOrder) {
      if ((cls == StrokeClass::Skeleton || cls == StrokeClass::Water) && !HasClass(strokes, cls))
        continue;
      std::string name = StrokeClassName(cls);
      out +=
          "<g inkscape:groupmode=\"layer\" inkscape:label=\"" + name + "\" id=\"layer-" + name +
          "\" fill=\"none\" stroke=\"#000\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n";
      add(out, cls);
      out += "</g>\n";
    }
  } else {
    for (size_t k = 0; k < params.pens.size(); ++k) {
      const SvgPen& pen = params.pens[k];
      const std::string id = "pen-" + std::to_string(k + 1);
      out += "<g inkscape:groupmode=\"layer\" inkscape:label=\"" + XmlEscape(pen.label) +
             "\" id=\"" + id + "\" stroke=\"" + XmlEscape(pen.color) + "\" " + kStyle + ">\n";
      for (StrokeClass cls : kLayerOrder) {
        if (!(pen.classes & (1u << static_cast<unsigned>(cls))) || !HasClass(strokes, cls))
          continue;
        const std::string name = StrokeClassName(cls);
        out += "<g inkscape:groupmode=\"layer\" inkscape:label=\"" + name + "\" id=\"" + id + "-" +
               name + "\">\n";
        add(out, cls);
        out += "</g>\n";
      }
      out += "</g>\n";
    }
  }
  out += "</svg>\n";
  return out.Take();
}

std::string EncodeSvg(const StrokeSet& strokes, const SvgParams& params) {
  const std::vector<std::string> pieces = EncodeSvgPieces(strokes, params);
  size_t bytes = 0;
  for (const std::string& piece : pieces) bytes += piece.size();
  std::string out;
  out.reserve(bytes);
  AdviseHugePages(out.data(), out.capacity());
  for (const std::string& piece : pieces) out += piece;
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

std::vector<float> InkCover(const StrokeSet& strokes, unsigned classes, int widthPx, int heightPx,
                            double pxPerMm) {
  std::vector<float> cover(static_cast<size_t>(widthPx) * heightPx, 0.0f);
  if (!strokes.HasPage()) return cover;
  const double pxPerPt = terrain::kMmPerPt * pxPerMm;
  for (const StrokeSet::Stroke& s : strokes.strokes) {
    if (!(classes & (1u << static_cast<unsigned>(s.cls)))) continue;
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i) {
      const glm::dvec2 a = strokes.page[i] * pxPerMm, b = strokes.page[i + 1] * pxPerMm;
      const double radius = 0.5 * strokes.widthPt[i] * pxPerPt;  // the segment's own width
      const double reach = radius + 0.5;
      int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x, b.x) - reach)));
      int x1 = std::min(widthPx - 1, static_cast<int>(std::ceil(std::max(a.x, b.x) + reach)));
      int y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y, b.y) - reach)));
      int y1 = std::min(heightPx - 1, static_cast<int>(std::ceil(std::max(a.y, b.y) + reach)));
      if (x0 > x1 || y0 > y1) continue;
      // Single precision relative to the segment start is ample at pixel scale.
      const float abx = static_cast<float>(b.x - a.x), aby = static_cast<float>(b.y - a.y);
      const float len2 = abx * abx + aby * aby, inv = len2 > 0 ? 1.0f / len2 : 0.0f;
      const float edge = static_cast<float>(reach);
      const float reach2 = static_cast<float>(reach * reach);
      const float ax = static_cast<float>(a.x), ay = static_cast<float>(a.y);
      const float tx = abx * inv;  // t advances by this per pixel step in x
      for (int y = y0; y <= y1; ++y) {
        float* row = &cover[static_cast<size_t>(y) * widthPx];
        const float qy = static_cast<float>(y) + 0.5f - ay;
        float qx = static_cast<float>(x0) + 0.5f - ax;
        float tRaw = (qx * abx + qy * aby) * inv;
        for (int x = x0; x <= x1; ++x, qx += 1.0f, tRaw += tx) {
          const float t = tRaw < 0.0f ? 0.0f : (tRaw > 1.0f ? 1.0f : tRaw);
          const float dx = qx - abx * t, dy = qy - aby * t;
          const float d2 = dx * dx + dy * dy;
          if (d2 >= reach2) continue;
          float c = edge - std::sqrt(d2);
          c = c > 1.0f ? 1.0f : c;
          row[x] = c > row[x] ? c : row[x];
        }
      }
    }
  }
  return cover;
}

Image RasterizeInk(const StrokeSet& strokes, int widthPx, int heightPx, double pxPerMm) {
  Image img(widthPx, heightPx, 1, 255);
  if (!strokes.HasPage()) return img;
  const std::vector<float> cover = InkCover(strokes, ~0u, widthPx, heightPx, pxPerMm);
  for (size_t k = 0; k < cover.size(); ++k)
    img.pixels[k] = static_cast<uint8_t>(255.0f * (1.0f - cover[k]) + 0.5f);
  return img;
}

Image RasterizePens(const StrokeSet& strokes, const std::vector<SvgPen>& pens, int widthPx,
                    int heightPx, double pxPerMm) {
  std::vector<float> light(static_cast<size_t>(widthPx) * heightPx * 3, 1.0f);
  for (const SvgPen& pen : pens) {
    const std::optional<Rgb> rgb = ParseCssColor(pen.color);
    const float c[3] = {rgb ? rgb->r / 255.0f : 0.0f, rgb ? rgb->g / 255.0f : 0.0f,
                        rgb ? rgb->b / 255.0f : 0.0f};
    const std::vector<float> cover = InkCover(strokes, pen.classes, widthPx, heightPx, pxPerMm);
    for (size_t k = 0; k < cover.size(); ++k)
      for (int i = 0; i < 3; ++i)
        light[3 * k + static_cast<size_t>(i)] *= 1.0f - cover[k] * (1.0f - c[i]);
  }
  Image img(widthPx, heightPx, 3, 255);
  for (size_t k = 0; k < light.size(); ++k)
    img.pixels[k] = static_cast<uint8_t>(255.0f * light[k] + 0.5f);
  return img;
}

PreviewSize PreviewSizeFor(const terrain::Camera& camera) {
  double pxPerMm = 1.0 / camera.mmPerPx();
  double longest = std::max(camera.pageWidthMm(), camera.pageHeightMm()) * pxPerMm;
  if (longest > kMaxPreviewSide) pxPerMm *= kMaxPreviewSide / longest;
  PreviewSize s;
  s.width = std::max(1, static_cast<int>(std::lround(camera.pageWidthMm() * pxPerMm)));
  s.height = std::max(1, static_cast<int>(std::lround(camera.pageHeightMm() * pxPerMm)));
  s.pxPerMm = pxPerMm;
  return s;
}

Image RasterizePreview(const StrokeSet& strokes, const terrain::Camera& camera,
                       const std::vector<SvgPen>& pens) {
  PreviewSize size = PreviewSizeFor(camera);
  if (!pens.empty()) return RasterizePens(strokes, pens, size.width, size.height, size.pxPerMm);
  return RasterizeInk(strokes, size.width, size.height, size.pxPerMm);
}

}  // namespace penrelief::lines
