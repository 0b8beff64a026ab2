#version 450 core
// A restyle as one full-screen pass: each pixel's ink is the maximum over its
// candidates (GlStrokes::BuildCandidates: the K segments nearest it whose
// centre line passes strokes.frag's mask test, as keys of distance and
// segment index) of strokes.frag's coverage, clamp(radius + 0.5 - distance,
// 0, 1), each radius the segment's own from radii.comp under this style.
// Every key is read (no early exit: llvmpipe runs the unrolled pass faster).
layout(binding = 0) uniform usamplerBuffer candidates;  // 8 keys a pixel, four a texel
layout(binding = 1) uniform samplerBuffer radii;        // R32F, output pixels
uniform vec2 outputSize;
uniform float buildRadius;  // the radius the lists were built for (their distance scale)
uniform uint lastSegment;   // the highest segment index (empty keys read it, and ink nothing)
// 0: coverage in red (a page); 1: black ink on white paper, as page.frag shows
// a page (coverage rounded to 8 bits first, so both give the same pixels).
uniform int inkOnPaper;
out vec4 color;

const uint kEmpty = 0xFFFFFFFFu;

float Coverage(uint key) {
  float distance = float(key >> 24u) * ((buildRadius + 0.5) / 255.0);
  float radius = texelFetch(radii, int(min(key & 0xFFFFFFu, lastSegment))).r;
  return key == kEmpty ? 0.0 : clamp(radius + 0.5 - distance, 0.0, 1.0);
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  int base = (p.y * int(outputSize.x) + p.x) * 2;
  uvec4 k0 = texelFetch(candidates, base), k1 = texelFetch(candidates, base + 1);
  float c = max(max(max(Coverage(k0.x), Coverage(k0.y)), max(Coverage(k0.z), Coverage(k0.w))),
                max(max(Coverage(k1.x), Coverage(k1.y)), max(Coverage(k1.z), Coverage(k1.w))));
  color = inkOnPaper == 0 ? vec4(c, 0.0, 0.0, 1.0) : vec4(vec3(1.0 - round(c * 255.0) / 255.0), 1.0);
}
