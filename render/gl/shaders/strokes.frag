#version 450 core
// Ink coverage of a width-graded segment, as RasterizeInk computes it
// (clamp(radius + 0.5 - distance, 0, 1), combined by maximum), where the
// nearest point of its centre line passes ClipToVisible's test: some mask
// sample in the 3 x 3 neighbourhood holds a surface no nearer than the point
// (within the relative depth slack), and the point lies inside the image.
layout(binding = 0) uniform sampler2D mask;  // farthest near / depth of each 3 x 3 (farthest.frag)
uniform float supersample;
uniform float keep;                          // 1 - depth tolerance
uniform float nearM;
uniform bool depthTest;
uniform bool points;                         // drawn as point sprites (strokes.vert)
uniform vec2 outputSize;
in vec2 qQuad;
flat in vec4 ends;
flat in vec4 image;
flat in vec3 depth;
out vec4 color;

bool Visible(vec2 px, float invDepth) {
  vec2 s = px * supersample;
  ivec2 size = textureSize(mask, 0);
  if (!(s.x >= 0.0 && s.y >= 0.0 && s.x < float(size.x) && s.y < float(size.y))) return false;
  // Mask rows run bottom to top in GL; sample row r (y down) is texel row size.y - 1 - r.
  float farthest = texelFetch(mask, ivec2(int(s.x), size.y - 1 - int(s.y)), 0).r;
  return invDepth * nearM >= farthest * keep;
}

void main() {
  // This fragment's centre in output pixels, y down.
  vec2 q = points ? vec2(gl_FragCoord.x, outputSize.y - gl_FragCoord.y) : qQuad;
  vec2 a = ends.xy, b = ends.zw;
  vec2 ab = b - a;
  float len2 = dot(ab, ab);
  float t = len2 > 0.0 ? clamp(dot(q - a, ab) / len2, 0.0, 1.0) : 0.0;
  float c = clamp(depth.z + 0.5 - length(q - a - ab * t), 0.0, 1.0);
  if (c <= 0.0) discard;
  if (depthTest) {
    // 1/depth is affine along the segment on screen, like its image position.
    vec2 px = mix(image.xy, image.zw, t);
    if (!Visible(px, mix(depth.x, depth.y, t))) discard;
  }
  color = vec4(c, 0.0, 0.0, 1.0);
}
