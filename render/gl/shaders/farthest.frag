#version 450 core
// VisibilityMask's neighbourhood, once per mask: each sample gets the
// farthest surface (least near / depth) of its 3 x 3 neighbourhood, so the
// stroke shader reads one texel instead of nine.
layout(binding = 0) uniform sampler2D mask;  // near / depth per sample, 0 for sky
void main() {
  ivec2 c = ivec2(gl_FragCoord.xy);
  ivec2 size = textureSize(mask, 0);
  float farthest = 1.0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      ivec2 t = c + ivec2(dx, dy);
      if (t.x < 0 || t.y < 0 || t.x >= size.x || t.y >= size.y) continue;
      farthest = min(farthest, texelFetch(mask, t, 0).r);
    }
  gl_FragDepth = farthest;
}
