#version 450 core
// A restyle as one full-screen pass: each pixel's ink is the maximum over its
// candidates (GlStrokes::BuildCandidates: the K segments nearest it whose
// centre line passes strokes.frag's mask test, as keys of distance and
// width grading) of strokes.frag's coverage, clamp(radius + 0.5 - distance,
// 0, 1), each radius graded from the uniforms as strokes.vert grades it.
layout(binding = 0) uniform usamplerBuffer candidates;  // K keys a pixel, four a texel
uniform vec2 outputSize;
uniform vec3 light;
uniform vec4 styleWidths;  // MW, SW, minimum width, silhouette width (pt)
uniform float pxPerPt;
uniform float minDrawnPt;
uniform float buildRadius;  // the radius the lists were built for (their distance scale)
uniform uint candidateCount;
uniform float reach;        // this style's widest radius + 0.5: keys farther ink nothing
out vec4 color;

// Equations 2-4 of the paper for four keys at once: W = SR MW SW + (1 - v)
// MW (1 - SW), SR kept in the key (7 bits), v = n.l from its octahedral
// normal (2 x 8 bits); then strokes.frag's coverage, the largest of the four.
float Coverage(uvec4 key) {
  vec4 distance = vec4(key >> 24u) / 255.0 * (buildRadius + 0.5);
  vec4 silhouette = vec4((key >> 23u) & 1u);
  vec4 slopeRatio = vec4((key >> 16u) & 0x7Fu) / 127.0;
  vec4 ox = vec4((key >> 8u) & 0xFFu) / 127.5 - 1.0, oy = vec4(key & 0xFFu) / 127.5 - 1.0;
  vec4 nz = 1.0 - abs(ox) - abs(oy);
  vec4 fold = vec4(lessThan(nz, vec4(0.0)));
  vec4 nx = mix(ox, (1.0 - abs(oy)) * sign(ox + 1e-30), fold);
  vec4 ny = mix(oy, (1.0 - abs(ox)) * sign(oy + 1e-30), fold);
  vec4 v = clamp((nx * light.x + ny * light.y + nz * light.z) * inversesqrt(nx * nx + ny * ny + nz * nz),
                 0.0, 1.0);
  vec4 w = slopeRatio * styleWidths.x * styleWidths.y + (1.0 - v) * styleWidths.x * (1.0 - styleWidths.y);
  vec4 formRadius = mix(vec4(-1.0), 0.5 * max(w, minDrawnPt) * pxPerPt,
                        vec4(greaterThanEqual(w, vec4(styleWidths.z))));
  vec4 radius = mix(formRadius, vec4(0.5 * max(styleWidths.w, minDrawnPt) * pxPerPt), silhouette);
  // Empty slots (all bits set) lie at the reach's end: no ink.
  vec4 c = clamp(radius + 0.5 - distance, 0.0, 1.0) * vec4(notEqual(key, uvec4(0xFFFFFFFFu)));
  return max(max(c.x, c.y), max(c.z, c.w));
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  int base = (p.y * int(outputSize.x) + p.x) * int(candidateCount / 4u);
  float c = 0.0;
  // Keys run nearest first: stop at the first beyond this style's reach.
  for (int j = 0; j < int(candidateCount / 4u); ++j) {
    uvec4 keys = texelFetch(candidates, base + j);
    if (float(keys.x >> 24) / 255.0 * (buildRadius + 0.5) >= reach) break;
    c = max(c, Coverage(keys));
    if (keys.w == 0xFFFFFFFFu || c >= 1.0) break;
  }
  color = vec4(c, 0.0, 0.0, 1.0);
}
