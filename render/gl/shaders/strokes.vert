#version 450 core
// One instance per stroke segment: a screen-aligned quad around the segment,
// reaching half its width plus half a pixel beyond it (round caps and joins
// come from the capsule distance in strokes.frag).
layout(location = 0) in vec4 inEnds;    // output pixels: (ax, ay, bx, by), y down
layout(location = 1) in vec4 inImage;   // image pixels of the mask's camera: (ax, ay, bx, by)
layout(location = 2) in vec3 inDepth;   // (1/depth at a, 1/depth at b, radius in output pixels)
layout(location = 3) in vec4 inNormalKind;  // parent facet normal, kind (see strokes_gl.h)
uniform vec2 outputSize;                // output pixels
uniform vec3 light;                     // unit vector towards the light
uniform vec4 styleWidths;               // MW, SW, minimum width, silhouette width (pt)
uniform float pxPerPt;
uniform float minDrawnPt;               // a pen's width: nothing narrower is drawn
out vec2 q;                             // this corner, output pixels
flat out vec4 ends;
flat out vec4 image;
flat out vec3 depth;
// Equations 2-4 of the paper, as FormLineWidth: W = SR MW SW + (1 - v) MW (1 - SW).
float FormLineWidth(vec3 n) {
  float slopeRatio = acos(clamp(n.z, -1.0, 1.0)) / 1.57079632679;
  float v = clamp(dot(n, light), 0.0, 1.0);
  return slopeRatio * styleWidths.x * styleWidths.y + (1.0 - v) * styleWidths.x * (1.0 - styleWidths.y);
}

void main() {
  vec2 a = inEnds.xy, b = inEnds.zw;
  float radius = inDepth.z;
  if (inNormalKind.w == 1.0) {
    float w = FormLineWidth(inNormalKind.xyz);
    radius = w >= styleWidths.z ? 0.5 * max(w, minDrawnPt) * pxPerPt : -1.0;
  } else if (inNormalKind.w == 2.0) {
    radius = 0.5 * max(styleWidths.w, minDrawnPt) * pxPerPt;
  } else {
    radius = max(radius, 0.5 * minDrawnPt * pxPerPt);
  }
  if (radius < 0.0) {  // too narrow for the style: not drawn
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    return;
  }
  float reach = radius + 0.5;
  vec2 d = b - a;
  float len = length(d);
  vec2 along = len > 0.0 ? d / len : vec2(1.0, 0.0);
  vec2 across = vec2(-along.y, along.x);
  int k = gl_VertexID;
  vec2 corner = (k == 0 || k == 2 ? a - along * reach : b + along * reach) +
                (k < 2 ? -across : across) * reach;
  q = corner;
  ends = inEnds;
  image = inImage;
  depth = vec3(inDepth.xy, radius);
  gl_Position = vec4(2.0 * corner.x / outputSize.x - 1.0, 1.0 - 2.0 * corner.y / outputSize.y, 0.0, 1.0);
}
