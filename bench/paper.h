// The paper as the simulated plotter inks it, against what the drawing aims
// at (issue 22): the ink blurred at 1 mm, its share of solid blacks, its
// agreement with the target tone, and the tone's spread. Shared by the
// hachure and pen-first benches.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/png_io.h"
#include "render/terrain/camera.h"

namespace penrelief::bench {

// Separable Gaussian blur of a float image; `weight` (same size) makes it a
// normalized convolution, so pixels of weight 0 (sky) do not bleed in.
std::vector<float> Blur(const std::vector<float>& v, const std::vector<float>* weight, int w, int h,
                        double sigma);

// Darkness (1 ink, 0 paper) of a gray or RGB(A) image's first channel.
std::vector<float> Darkness(const Image& img);

struct PaperFit {
  double correlation = 0, mae = 0, meanTarget = 0, meanInk = 0;
  double above85 = 0, above70 = 0;  // share of terrain pixels whose blurred ink passes 85%, 70%
  size_t pixels = 0;                // terrain pixels compared
};

// The simulated ink (area mm, inkPxPerMm, 0 = ink) blurred at lines::kToneBlurMm against
// the target tone image (view pixels, gray + alpha as ToneImage) blurred
// alike, over the terrain's pixels; the page lies at offsetMm on the area,
// scaled by `scale`.
PaperFit ComparePaper(const Image& ink, const Image& tone, const terrain::Camera& cam,
                      glm::dvec2 offsetMm, double scale, double inkPxPerMm);

// Share of the terrain (alpha) of a ToneImage whose tone is below `light`
// and above `dark` (the lightest and darkest tenth: 0.1 and 0.9), and its mean.
struct ToneTenths {
  double lightest = 0, darkest = 0, mean = 0;
};
ToneTenths TenthsOf(const Image& tone, double light = 0.1, double dark = 0.9);

// Pearson correlation of two equal-sized float images.
double Correlation(const std::vector<float>& a, const std::vector<float>& b);

Image ReadPng(const std::string& path);

}  // namespace penrelief::bench
