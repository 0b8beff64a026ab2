#include "bench/paper.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "render/lines/hachures.h"

namespace penrelief::bench {

std::vector<float> Blur(const std::vector<float>& v, const std::vector<float>* weight, int w, int h,
                        double sigma) {
  int r = static_cast<int>(std::ceil(3 * sigma));
  std::vector<float> k(static_cast<size_t>(2 * r + 1));
  for (int i = -r; i <= r; ++i)
    k[static_cast<size_t>(i + r)] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
  auto pass = [&](const std::vector<float>& in, bool horizontal) {
    std::vector<float> out(in.size(), 0.0f);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        float s = 0, ks = 0;
        for (int i = -r; i <= r; ++i) {
          int xx = horizontal ? x + i : x, yy = horizontal ? y : y + i;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          float kk = k[static_cast<size_t>(i + r)];
          s += kk * in[static_cast<size_t>(yy) * w + xx];
          ks += kk;
        }
        out[static_cast<size_t>(y) * w + x] = s / ks;
      }
    return out;
  };
  if (!weight) return pass(pass(v, true), false);
  std::vector<float> vw(v.size());
  for (size_t i = 0; i < v.size(); ++i) vw[i] = v[i] * (*weight)[i];
  std::vector<float> num = pass(pass(vw, true), false), den = pass(pass(*weight, true), false);
  for (size_t i = 0; i < v.size(); ++i) num[i] = den[i] > 1e-6f ? num[i] / den[i] : 0.0f;
  return num;
}

std::vector<float> Darkness(const Image& img) {
  std::vector<float> d(static_cast<size_t>(img.width) * img.height);
  for (size_t i = 0; i < d.size(); ++i)
    d[i] = 1.0f - img.pixels[i * static_cast<size_t>(img.channels)] / 255.0f;
  return d;
}

PaperFit ComparePaper(const Image& ink, const Image& tone, const terrain::Camera& cam,
                      glm::dvec2 offsetMm, double scale, double inkPxPerMm) {
  std::vector<float> dark =
      Blur(Darkness(ink), nullptr, ink.width, ink.height, lines::kToneBlurMm * inkPxPerMm);
  std::vector<float> t = Darkness(tone), a(t.size());
  for (size_t i = 0; i < t.size(); ++i) a[i] = tone.pixels[2 * i + 1] / 255.0f;
  std::vector<float> tb =
      Blur(t, &a, tone.width, tone.height, lines::kToneBlurMm / (cam.mmPerPx() * scale));
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, sad = 0, n85 = 0, n70 = 0;
  for (int y = 0; y < tone.height; ++y)
    for (int x = 0; x < tone.width; ++x) {
      size_t i = static_cast<size_t>(y) * tone.width + x;
      if (a[i] < 1.0f) continue;
      glm::dvec2 mm = offsetMm + scale * cam.PageFromScreen({x + 0.5, y + 0.5});
      int ix = static_cast<int>(mm.x * inkPxPerMm), iy = static_cast<int>(mm.y * inkPxPerMm);
      if (ix < 0 || iy < 0 || ix >= ink.width || iy >= ink.height) continue;
      double X = tb[i], Y = dark[static_cast<size_t>(iy) * ink.width + ix];
      n += 1;
      sx += X;
      sy += Y;
      sxx += X * X;
      syy += Y * Y;
      sxy += X * Y;
      sad += std::abs(X - Y);
      n85 += Y > 0.85;
      n70 += Y > 0.70;
    }
  PaperFit f;
  f.pixels = static_cast<size_t>(n);
  if (n < 2) return f;
  double cov = sxy / n - sx / n * sy / n, vx = sxx / n - sx / n * sx / n,
         vy = syy / n - sy / n * sy / n;
  f.correlation = vx > 0 && vy > 0 ? cov / std::sqrt(vx * vy) : 0.0;
  f.mae = sad / n;
  f.meanTarget = sx / n;
  f.meanInk = sy / n;
  f.above85 = n85 / n;
  f.above70 = n70 / n;
  return f;
}

ToneTenths TenthsOf(const Image& tone, double light, double dark) {
  double n = 0, lo = 0, hi = 0, sum = 0;
  for (size_t i = 0; i + 1 < tone.pixels.size(); i += 2) {
    if (tone.pixels[i + 1] < 255) continue;
    const double t = 1.0 - tone.pixels[i] / 255.0;
    n += 1;
    lo += t < light;
    hi += t > dark;
    sum += t;
  }
  ToneTenths out;
  if (n > 0) out = {lo / n, hi / n, sum / n};
  return out;
}

double Correlation(const std::vector<float>& a, const std::vector<float>& b) {
  double n = static_cast<double>(a.size()), sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sx += a[i];
    sy += b[i];
    sxx += static_cast<double>(a[i]) * a[i];
    syy += static_cast<double>(b[i]) * b[i];
    sxy += static_cast<double>(a[i]) * b[i];
  }
  double cov = sxy / n - sx / n * sy / n, vx = sxx / n - sx / n * sx / n,
         vy = syy / n - sy / n * sy / n;
  return vx > 0 && vy > 0 ? cov / std::sqrt(vx * vy) : 0.0;
}

Image ReadPng(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return DecodePng(ss.str(), path);
}

}  // namespace penrelief::bench
