#version 450 core
// Each segment's drawn radius under a style, once per draw (GlStrokes::Grade):
// a form line's width by equations 2-4 of the paper over its parent facet's
// normal (FormLineWidth), a silhouette's the style's, a fixed stroke its own;
// none narrower than a pen; negative when the style does not draw it (W below
// the minimum width). strokes.vert and candidates.frag read it.
layout(local_size_x = 64) in;
// The segments (strokes.vert's Segment) as four RGBA32F texels each: ends,
// image, depth (1/depth at a and b, own radius in output pixels, 0) and the
// parent facet normal with the kind (see strokes_gl.h).
layout(binding = 0) uniform samplerBuffer segments;
layout(std430, binding = 1) writeonly buffer Radii { float radii[]; };
uniform uint count;
uniform vec3 light;        // unit vector towards the light
uniform vec4 styleWidths;  // MW, SW, minimum width, silhouette width (pt)
uniform float pxPerPt;
uniform float minDrawnPt;  // a pen's width: nothing narrower is drawn

// W = SR MW SW + (1 - v) MW (1 - SW), as FormLineWidth.
float FormLineWidth(vec3 n) {
  float slopeRatio = acos(clamp(n.z, -1.0, 1.0)) / 1.57079632679;
  float v = clamp(dot(n, light), 0.0, 1.0);
  return slopeRatio * styleWidths.x * styleWidths.y + (1.0 - v) * styleWidths.x * (1.0 - styleWidths.y);
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= count) return;
  vec4 normalKind = texelFetch(segments, int(4u * i + 3u));
  float radius = texelFetch(segments, int(4u * i + 2u)).z;
  if (normalKind.w == 1.0) {
    float w = FormLineWidth(normalKind.xyz);
    radius = w >= styleWidths.z ? 0.5 * max(w, minDrawnPt) * pxPerPt : -1.0;
  } else if (normalKind.w == 2.0) {
    radius = 0.5 * max(styleWidths.w, minDrawnPt) * pxPerPt;
  } else {
    radius = max(radius, 0.5 * minDrawnPt * pxPerPt);
  }
  radii[i] = radius;
}
