#version 450 core
// Six vertices per stroke segment: a screen-aligned quad around the segment,
// reaching half its width plus half a pixel beyond it (round caps and joins
// come from the capsule distance in strokes.frag). With `points`, one vertex
// per segment instead: a point sprite whose square holds that quad (llvmpipe
// sets up one point far faster than two triangles).
struct Segment {
  vec4 ends;        // output pixels: (ax, ay, bx, by), y down
  vec4 image;       // image pixels of the mask's camera: (ax, ay, bx, by)
  vec4 depth;       // (1/depth at a, 1/depth at b, radius in output pixels, 0)
  vec4 normalKind;  // parent facet normal, kind (see strokes_gl.h)
};
layout(std430, binding = 0) readonly buffer Segments { Segment segments[]; };
uniform vec2 outputSize;                // output pixels
uniform vec3 light;                     // unit vector towards the light
uniform vec4 styleWidths;               // MW, SW, minimum width, silhouette width (pt)
uniform float pxPerPt;
uniform float minDrawnPt;               // a pen's width: nothing narrower is drawn
uniform bool points;                    // one point sprite per segment
uniform int first;                      // the segment of vertex 0
out vec2 qQuad;                           // this corner, output pixels (quads only)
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
  Segment seg = segments[first + (points ? gl_VertexID : gl_VertexID / 6)];
  vec4 inEnds = seg.ends, inImage = seg.image, inDepth = seg.depth, inNormalKind = seg.normalKind;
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
  ends = inEnds;
  image = inImage;
  depth = vec3(inDepth.xy, radius);
  if (points) {  // the square around the capsule's box: every fragment centre it inks
    vec2 c = 0.5 * (a + b), box = abs(b - a) + 2.0 * reach;
    gl_PointSize = max(box.x, box.y);
    qQuad = c;
    gl_Position = vec4(2.0 * c.x / outputSize.x - 1.0, 1.0 - 2.0 * c.y / outputSize.y, 0.0, 1.0);
    return;
  }
  vec2 d = b - a;
  float len = length(d);
  vec2 along = len > 0.0 ? d / len : vec2(1.0, 0.0);
  vec2 across = vec2(-along.y, along.x);
  const int kCorner[6] = int[6](0, 1, 2, 2, 1, 3);
  int k = kCorner[gl_VertexID % 6];
  vec2 corner = (k == 0 || k == 2 ? a - along * reach : b + along * reach) +
                (k < 2 ? -across : across) * reach;
  qQuad = corner;
  gl_Position = vec4(2.0 * corner.x / outputSize.x - 1.0, 1.0 - 2.0 * corner.y / outputSize.y, 0.0, 1.0);
}
