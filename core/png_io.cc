#include "core/png_io.h"

#include <png.h>

#include "core/error.h"

namespace penrelief {
namespace {

png_uint_32 FormatFor(int channels) {
  switch (channels) {
    case 1:
      return PNG_FORMAT_GRAY;
    case 2:
      return PNG_FORMAT_GA;
    case 3:
      return PNG_FORMAT_RGB;
    default:
      return PNG_FORMAT_RGBA;
  }
}

}  // namespace

std::string EncodePng(const Image& image) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = FormatFor(image.channels);
  png.flags = PNG_IMAGE_FLAG_FAST;  // faster zlib settings; still lossless
  png_alloc_size_t size = 0;
  png_int_32 stride = image.width * image.channels;
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, image.pixels.data(), stride, nullptr))
    ThrowData(std::string("PNG encoding failed: ") + png.message);
  std::string out(size, '\0');
  if (!png_image_write_to_memory(&png, out.data(), &size, 0, image.pixels.data(), stride, nullptr))
    ThrowData(std::string("PNG encoding failed: ") + png.message);
  out.resize(size);
  return out;
}

Image DecodePng(std::string_view bytes, const std::string& name) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size()))
    ThrowData(name + ": not a PNG file (" + png.message + ")");
  int channels = static_cast<int>(PNG_IMAGE_PIXEL_CHANNELS(png.format));
  png.format = FormatFor(channels);
  Image image(static_cast<int>(png.width), static_cast<int>(png.height), channels);
  if (!png_image_finish_read(&png, nullptr, image.pixels.data(), image.width * channels, nullptr)) {
    std::string message = png.message;
    png_image_free(&png);
    ThrowData(name + ": damaged PNG file (" + message + ")");
  }
  return image;
}

}  // namespace penrelief
