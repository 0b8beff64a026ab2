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
out vec4 color;

// Equations 2-4 of the paper, as FormLineWidth: W = SR MW SW + (1 - v) MW (1 - SW).
float FormLineWidth(vec3 n) {
  float slopeRatio = acos(clamp(n.z, -1.0, 1.0)) / 1.57079632679;
  float v = clamp(dot(n, light), 0.0, 1.0);
  return slopeRatio * styleWidths.x * styleWidths.y + (1.0 - v) * styleWidths.x * (1.0 - styleWidths.y);
}

float Coverage(uint key) {
  if (key == 0xFFFFFFFFu) return 0.0;
  float distance = float(key >> 24) / 255.0 * (buildRadius + 0.5);
  float radius;
  if ((key & 0x800000u) != 0u) {
    radius = 0.5 * max(styleWidths.w, minDrawnPt) * pxPerPt;
  } else {
    vec2 o = vec2((key >> 11) & 0x7FFu, key & 0x7FFu) / 2047.0 * 2.0 - 1.0;
    vec3 n = vec3(o, 1.0 - abs(o.x) - abs(o.y));
    if (n.z < 0.0) n.xy = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    float w = FormLineWidth(normalize(n));
    if (w < styleWidths.z) return 0.0;
    radius = 0.5 * max(w, minDrawnPt) * pxPerPt;
  }
  return clamp(radius + 0.5 - distance, 0.0, 1.0);
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  int base = (p.y * int(outputSize.x) + p.x) * int(candidateCount / 4u);
  float c = 0.0;
  for (int j = 0; j < int(candidateCount / 4u); ++j) {
    uvec4 keys = texelFetch(candidates, base + j);
    c = max(c, max(max(Coverage(keys.x), Coverage(keys.y)), max(Coverage(keys.z), Coverage(keys.w))));
    if (keys.w == 0xFFFFFFFFu) break;
  }
  color = vec4(c, 0.0, 0.0, 1.0);
}
