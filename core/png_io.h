// 8-bit images and PNG encoding through libpng's simplified API (no
// timestamps or text chunks, so the same pixels give the same bytes).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace penrelief {

// Row-major 8-bit pixels, `channels` per pixel: 1 gray, 3 RGB, 4 RGBA.
struct Image {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::vector<uint8_t> pixels;

  Image() = default;
  Image(int w, int h, int c, uint8_t fill = 0)
      : width(w), height(h), channels(c), pixels(static_cast<size_t>(w) * h * c, fill) {}
  uint8_t* at(int x, int y) { return &pixels[(static_cast<size_t>(y) * width + x) * channels]; }
  const uint8_t* at(int x, int y) const {
    return &pixels[(static_cast<size_t>(y) * width + x) * channels];
  }
};

// Encodes an image as PNG bytes.
std::string EncodePng(const Image& image);

// Decodes PNG bytes into an image with the file's channel count (1, 2, 3 or 4);
// throws a data Error naming `name` when the bytes are not a PNG.
Image DecodePng(std::string_view bytes, const std::string& name);

}  // namespace penrelief
