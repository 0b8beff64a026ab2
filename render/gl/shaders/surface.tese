#version 450 core
// Evaluates the clamped uniform cubic B-spline surface of render/terrain/bspline.h
// (Piegl and Tiller A2.2 on the knots 0,0,0,0,1,...,n-3,n-3,n-3,n-3) and
// projects it for the mask: clip w is the depth along the view axis and clip
// z the near distance, so window depth is near / depth (1/depth scaled).
layout(quads, equal_spacing, ccw) in;
layout(binding = 1) uniform sampler1D controlX;  // nx eastings
layout(binding = 2) uniform sampler1D controlY;  // ny northings
uniform ivec2 netSize;   // (nx, ny)
uniform mat4 clipFromWorld;
patch in ivec2 tPatch;
patch in vec4 tRect;
patch in float tZ[16];
out vec3 worldPos;

float Knot(int count, int k) { return float(clamp(k - 3, 0, count - 3)); }

vec4 Basis(int count, int span, float t) {
  int i = span + 3;
  float N[4];
  float left[4];
  float right[4];
  N[0] = 1.0;
  for (int j = 1; j <= 3; ++j) {
    left[j] = t - Knot(count, i + 1 - j);
    right[j] = Knot(count, i + j) - t;
    float saved = 0.0;
    for (int r = 0; r < j; ++r) {
      float temp = N[r] / (right[r + 1] + left[j - r]);
      N[r] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    N[j] = saved;
  }
  return vec4(N[0], N[1], N[2], N[3]);
}

void main() {
  float su = mix(tRect.x, tRect.y, gl_TessCoord.x);
  float sv = mix(tRect.z, tRect.w, gl_TessCoord.y);
  vec4 bu = Basis(netSize.x, tPatch.x, float(tPatch.x) + su);
  vec4 bv = Basis(netSize.y, tPatch.y, float(tPatch.y) + sv);
  float x = 0.0, y = 0.0, z = 0.0;
  for (int a = 0; a < 4; ++a) x += bu[a] * texelFetch(controlX, tPatch.x + a, 0).r;
  for (int b = 0; b < 4; ++b) {
    y += bv[b] * texelFetch(controlY, tPatch.y + b, 0).r;
    float row = 0.0;
    for (int a = 0; a < 4; ++a) row += bu[a] * tZ[b * 4 + a];
    z += bv[b] * row;
  }
  worldPos = vec3(x, y, z);
  gl_Position = clipFromWorld * vec4(worldPos, 1.0);
}
