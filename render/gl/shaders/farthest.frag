#version 450 core
// VisibilityMask's neighbourhood, once per mask: each sample gets the
// farthest surface (least near / depth) of its 3 x 3 neighbourhood, so the
// stroke shader reads one texel instead of nine. Separable: run along x, then
// along y over the first pass's result. A neighbour off the mask is skipped;
// clamping to the edge reads an in-range one instead, which leaves the least as it is.
layout(binding = 0) uniform sampler2D mask;  // near / depth per sample, 0 for sky
uniform ivec2 axis;                          // (1, 0) or (0, 1)
void main() {
  ivec2 c = ivec2(gl_FragCoord.xy);
  ivec2 last = textureSize(mask, 0) - 1;
  gl_FragDepth = min(texelFetch(mask, c, 0).r,
                     min(texelFetch(mask, clamp(c - axis, ivec2(0), last), 0).r,
                         texelFetch(mask, clamp(c + axis, ivec2(0), last), 0).r));
}
