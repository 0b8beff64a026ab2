#version 450 core
// One instance per stroke segment: a screen-aligned quad around the segment,
// reaching half its width plus half a pixel beyond it (round caps and joins
// come from the capsule distance in strokes.frag).
layout(location = 0) in vec4 inEnds;    // output pixels: (ax, ay, bx, by), y down
layout(location = 1) in vec4 inImage;   // image pixels of the mask's camera: (ax, ay, bx, by)
layout(location = 2) in vec3 inDepth;   // (1/depth at a, 1/depth at b, radius in output pixels)
uniform vec2 outputSize;                // output pixels
out vec2 q;                             // this corner, output pixels
flat out vec4 ends;
flat out vec4 image;
flat out vec3 depth;
void main() {
  vec2 a = inEnds.xy, b = inEnds.zw;
  float reach = inDepth.z + 0.5;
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
  depth = inDepth;
  gl_Position = vec4(2.0 * corner.x / outputSize.x - 1.0, 1.0 - 2.0 * corner.y / outputSize.y, 0.0, 1.0);
}
