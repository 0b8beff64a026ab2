#include "render/lines/stroke_io.h"

#include "core/format.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <optional>
#include <string_view>

#include "core/big_vector.h"
#include "core/color.h"
#include "core/json.h"
#include "core/parallel.h"
#include "core/text_buffer.h"
#include "render/terrain/camera.h"

namespace penrelief::lines {
namespace {

// The SVG is made in runs of strokes of at least this many points, at most
// this many runs: small enough that a file takes the first while the rest
// are made.
constexpr size_t kSvgRunPoints = size_t{1} << 16;
constexpr size_t kSvgRunsMax = 64;

// std::llround of `s` (half away from zero) for |s| < 2^63, inline: the
// library call was a tenth of the SVG's time.
inline int64_t RoundHalfAway(double s) {
  const int64_t q = static_cast<int64_t>(s);
  const double f = s - static_cast<double>(q);  // exact: the fraction of s
  return q + (f >= 0.5) - (f <= -0.5);
}

constexpr int64_t kScale[] = {1, 10, 100, 1000, 10000, 100000, 1000000};
constexpr size_t kNumberMax = 24;  // the most bytes WriteFixed or PathNumbers::Number writes

// q / 10^decimals in fixed point with trailing zeros (and a bare point)
// removed, "-0" as "0", written at p; returns the end. Integer arithmetic
// (std::to_chars for doubles was 2.4 times slower here).
char* WriteFixed(char* p, int64_t q, int decimals) {
  const bool negative = q < 0;
  uint64_t u = negative ? 0 - static_cast<uint64_t>(q) : static_cast<uint64_t>(q);
  int fraction = decimals;
  while (fraction > 0 && u % 10 == 0) {
    u /= 10;
    --fraction;
  }
  if (negative && u != 0) *p++ = '-';
  int digits = 1;
  for (uint64_t t = u; t >= 10; t /= 10) ++digits;
  digits = std::max(digits, fraction + 1);
  char* const end = p + digits + (fraction > 0 ? 1 : 0);
  char* w = end;
  for (int k = 0; k < fraction; ++k) {
    *--w = static_cast<char>('0' + u % 10);
    u /= 10;
  }
  if (fraction > 0) *--w = '.';
  while (w > p) {
    *--w = static_cast<char>('0' + u % 10);
    u /= 10;
  }
  return end;
}

// A whole number's digits at p; returns the end.
char* WriteWhole(char* p, uint64_t v) {
  if (v < 10) {
    *p++ = static_cast<char>('0' + v);
    return p;
  }
  int digits = 2;
  for (uint64_t t = v; t >= 100; t /= 10) ++digits;
  char* w = p + digits;
  while (w > p) {
    *--w = static_cast<char>('0' + v % 10);
    v /= 10;
  }
  return p + digits;
}

// `v` to `decimals` decimals as WriteFixed writes it.
std::string FixedText(double v, int decimals) {
  decimals = std::clamp(decimals, 0, 6);
  char buf[kNumberMax];
  const char* end =
      WriteFixed(buf, RoundHalfAway(v * static_cast<double>(kScale[decimals])), decimals);
  return std::string(buf, static_cast<size_t>(end - buf));
}

char* Put(char* p, std::string_view text) {
  std::memcpy(p, text.data(), text.size());
  return p + text.size();
}

// Path data's numbers, page micrometres written as millimetres, with only
// the separators SVG's grammar needs: none before a minus sign, none before
// a bare fraction that follows a number with a point (".965" after "1.695").
class PathNumbers {
 public:
  // A command letter; the number after it needs no separator.
  char* Command(char* p, char c) {
    *p++ = c;
    first_ = true;
    return p;
  }
  // WriteFixed(um, 3) with a bare fraction (".5"), one division each for the
  // millimetres and the fraction: a drawing's numbers are most of the SVG's time.
  char* Number(char* p, int64_t um) {
    const uint64_t a = um < 0 ? 0 - static_cast<uint64_t>(um) : static_cast<uint64_t>(um);
    const uint64_t mm = a / 1000;
    const unsigned fraction = static_cast<unsigned>(a - mm * 1000);
    if (!first_ && um >= 0 && !(mm == 0 && fraction != 0 && lastHadPoint_)) *p++ = ' ';
    first_ = false;
    lastHadPoint_ = fraction != 0;
    if (um < 0) *p++ = '-';
    if (mm != 0 || fraction == 0) p = WriteWhole(p, mm);
    if (fraction != 0) {
      const unsigned d1 = fraction / 100, d2 = fraction / 10 % 10, d3 = fraction % 10;
      *p++ = '.';
      *p++ = static_cast<char>('0' + d1);
      if (d2 != 0 || d3 != 0) *p++ = static_cast<char>('0' + d2);
      if (d3 != 0) *p++ = static_cast<char>('0' + d3);
    }
    return p;
  }

 private:
  bool first_ = true, lastHadPoint_ = false;
};

// The paths of class `cls` among strokes first..end - 1: runs of segments
// with the same quantized width, one each, as a move and relative lines
// whose steps are taken between rounded points (so no rounding accumulates).
void AppendClass(TextBuffer& out, const StrokeSet& strokes, StrokeClass cls, double step,
                 size_t first, size_t end) {
  static constexpr std::string_view kHead = "<path stroke-width=\"", kData = "\" d=\"",
                                    kTail = "\"/>\n";
  auto segWidth = [&](uint32_t i) {
    return std::max(1.0, static_cast<double>(RoundHalfAway(strokes.widthPt[i] / step))) * step;
  };
  auto um = [](double mm) { return RoundHalfAway(mm * 1000.0); };
  for (size_t si = first; si < end; ++si) {
    const StrokeSet::Stroke& s = strokes.strokes[si];
    if (s.cls != cls || s.count < 2) continue;
    uint32_t i = s.first, last = s.first + s.count - 1;
    while (i < last) {
      double w = segWidth(i);
      uint32_t j = i + 1;
      while (j < last && segWidth(j) == w) ++j;
      char* p = out.Room(kHead.size() + kNumberMax + kData.size() +
                         (j - i + 1) * (2 * kNumberMax + 2) + 2 + kTail.size());
      p = Put(p, kHead);
      p = WriteFixed(p, RoundHalfAway(w * terrain::kMmPerPt * 10000.0), 4);
      p = Put(p, kData);
      PathNumbers numbers;
      int64_t x = um(strokes.page[i].x), y = um(strokes.page[i].y);
      p = numbers.Command(p, 'M');
      p = numbers.Number(p, x);
      p = numbers.Number(p, y);
      p = numbers.Command(p, 'l');
      for (uint32_t k = i + 1; k <= j; ++k) {
        const int64_t nx = um(strokes.page[k].x), ny = um(strokes.page[k].y);
        p = numbers.Number(p, nx - x);
        p = numbers.Number(p, ny - y);
        x = nx;
        y = ny;
      }
      out.SetEnd(Put(p, kTail));
      i = j;
    }
  }
}

// The SVG's order: the text between the layers, and where each class's
// paths go (every run's, in run order).
struct SvgLayout {
  struct Item {
    std::string text;
    int cls = -1;  // >= 0: the paths of this class, not text
  };
  std::vector<Item> items;

  SvgLayout& operator+=(std::string_view text) {
    if (items.empty() || items.back().cls >= 0) items.emplace_back();
    items.back().text += text;
    return *this;
  }
  void Number(double v, int decimals) { *this += FixedText(v, decimals); }
  void Add(StrokeClass cls) { items.push_back({"", static_cast<int>(cls)}); }
};

bool HasClass(const StrokeSet& strokes, StrokeClass cls) {
  return std::any_of(strokes.strokes.begin(), strokes.strokes.end(),
                     [cls](const auto& s) { return s.cls == cls; });
}

// Bottom to top: form lines, skeletal lines, rivers, silhouettes.
constexpr StrokeClass kLayerOrder[] = {StrokeClass::FormLine, StrokeClass::Skeleton,
                                       StrokeClass::Water, StrokeClass::Silhouette};

SvgLayout LayOutSvg(const StrokeSet& strokes, const SvgParams& params) {
  SvgLayout out;
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out +=
      "<svg xmlns=\"http://www.w3.org/2000/svg\" "
      "xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\" width=\"";
  out.Number(strokes.pageWidthMm, 3);
  out += "mm\" height=\"";
  out.Number(strokes.pageHeightMm, 3);
  out += "mm\" viewBox=\"0 0 ";
  out.Number(strokes.pageWidthMm, 3);
  out += " ";
  out.Number(strokes.pageHeightMm, 3);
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
      out.Add(cls);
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
        out.Add(cls);
        out += "</g>\n";
      }
      out += "</g>\n";
    }
  }
  out += "</svg>\n";
  return out;
}

}  // namespace

void WriteSvg(const StrokeSet& strokes, const SvgParams& params,
              const std::function<void(std::string_view)>& write) {
  const double step = params.widthStepPt > 0 ? params.widthStepPt : 0.25;
  const SvgLayout layout = LayOutSvg(strokes, params);
  // Runs of strokes with about equal points, each class's paths of a run
  // one text, made on the stage's threads in order while the caller writes
  // those made: texts[run][class], in run order the text one pass would make.
  const std::vector<size_t> cut =
      strokes.HasPage() ? StrokeRuns(strokes, kSvgRunPoints, kSvgRunsMax) : std::vector<size_t>{0};
  const size_t runs = cut.size() - 1;
  std::vector<PerThread<std::array<TextBuffer, kStrokeClassCount>>> texts(runs);
  InOrder made(runs, StageThreads(), [&](size_t k) {
    const size_t first = cut[k], end = cut[k + 1];
    std::array<size_t, kStrokeClassCount> points{}, count{};
    for (size_t si = first; si < end; ++si) {
      points[static_cast<int>(strokes.strokes[si].cls)] += strokes.strokes[si].count;
      ++count[static_cast<int>(strokes.strokes[si].cls)];
    }
    for (int c = 0; c < kStrokeClassCount; ++c) {
      if (count[c] == 0) continue;
      // Room for about 20 bytes a point and 64 a path: it rarely grows.
      texts[k].value[c] = TextBuffer(512 + points[c] * 20 + count[c] * 64);
      AppendClass(texts[k].value[c], strokes, static_cast<StrokeClass>(c), step, first, end);
    }
  });
  for (const SvgLayout::Item& item : layout.items) {
    if (item.cls < 0) {
      write(item.text);
      continue;
    }
    for (size_t k = 0; k < runs; ++k) {
      made.Wait(k);
      const TextBuffer& text = texts[k].value[static_cast<size_t>(item.cls)];
      if (!text.empty()) write(text.view());
    }
  }
}

std::string EncodeSvg(const StrokeSet& strokes, const SvgParams& params) {
  std::string out;
  WriteSvg(strokes, params, [&](std::string_view piece) { out += piece; });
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
