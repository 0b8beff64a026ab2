#version 450 core
// Six vertices per stroke segment: a screen-aligned quad around the segment,
// reaching half its width plus half a pixel beyond it (round caps and joins
// come from the capsule distance in strokes.frag). With `points`, one vertex
// per segment instead: a point sprite whose square holds that quad (llvmpipe
// sets up one point far faster than two triangles). Each segment's radius
// comes graded from radii.comp.
// The segments (strokes_gl.h's GlSegment) as four RGBA32F texels each: ends
// in output pixels (ax, ay, bx, by), y down; image pixels of the mask's
// camera; (1/depth at a, 1/depth at b, own radius, 0); normal and kind.
// Texel fetches, not a storage buffer: llvmpipe gathers them faster.
layout(binding = 1) uniform samplerBuffer segments;
layout(binding = 2) uniform samplerBuffer radii;  // radii.comp's, output pixels
uniform vec2 outputSize;                // output pixels
uniform bool points;                    // one point sprite per segment
uniform int first;                      // the segment of vertex 0
out vec2 qQuad;                           // this corner, output pixels (quads only)
flat out vec4 ends;
flat out vec4 image;
flat out vec3 depth;

void main() {
  int index = first + (points ? gl_VertexID : gl_VertexID / 6);
  float radius = texelFetch(radii, index).r;
  if (radius < 0.0) {  // too narrow for the style: not drawn
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    return;
  }
  vec4 inEnds = texelFetch(segments, 4 * index);
  vec2 a = inEnds.xy, b = inEnds.zw;
  float reach = radius + 0.5;
  ends = inEnds;
  image = texelFetch(segments, 4 * index + 1);
  depth = vec3(texelFetch(segments, 4 * index + 2).xy, radius);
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
