#version 450 core
// The ink canvas (0 = ink) on white paper, each screen pixel the area mean of
// the canvas under it (the CPU reference: sim::CompareInk's resampling). It
// reads the finest pyramid level whose texels (each the exact mean of 2^L x
// 2^L canvas pixels) still put at most 8 across a pixel, weighting each by
// how much of the pixel's footprint it covers.
layout(binding = 0) uniform sampler2D ink;
uniform float texelsPerPixel;  // canvas (level 0) pixels per screen pixel
uniform int maxLevel;
in vec2 uv;
out vec4 color;
void main() {
  int level = clamp(int(floor(log2(max(texelsPerPixel / 4.0, 1.0)))), 0, maxLevel);
  ivec2 size0 = textureSize(ink, 0), size = textureSize(ink, level);
  float scale = float(1 << level);
  vec2 c = uv * vec2(size0) / scale;  // centre in level texels
  float half_ = 0.5 * texelsPerPixel / scale;
  vec2 lo = c - half_, hi = c + half_;
  float sum = 0.0, weight = 0.0;
  for (int y = int(floor(lo.y)); y < int(ceil(hi.y)); ++y) {
    float wy = min(hi.y, float(y + 1)) - max(lo.y, float(y));
    for (int x = int(floor(lo.x)); x < int(ceil(hi.x)); ++x) {
      float wx = min(hi.x, float(x + 1)) - max(lo.x, float(x));
      ivec2 t = clamp(ivec2(x, y), ivec2(0), size - 1);
      sum += wx * wy * texelFetch(ink, t, level).r;
      weight += wx * wy;
    }
  }
  float v = weight > 0.0 ? sum / weight : 1.0;
  color = vec4(v, v, v, 1.0);
}
