#version 450 core
// Sets the levels planned on the CPU by PlanTessellation (the same density and
// error rule as Tessellate) and gathers the patch's 4 x 4 control heights.
layout(vertices = 1) out;
layout(binding = 0) uniform sampler2D controlZ;  // nx x ny heights (texel (i, j))
flat in ivec2 vPatch[];
in vec4 vRect[];
in vec4 vOuter[];
in vec2 vInner[];
patch out ivec2 tPatch;
patch out vec4 tRect;
patch out float tZ[16];  // tZ[b * 4 + a] = control height (pu + a, pv + b)
void main() {
  tPatch = vPatch[0];
  tRect = vRect[0];
  for (int b = 0; b < 4; ++b)
    for (int a = 0; a < 4; ++a)
      tZ[b * 4 + a] = texelFetch(controlZ, vPatch[0] + ivec2(a, b), 0).r;
  gl_TessLevelOuter[0] = vOuter[0].x;
  gl_TessLevelOuter[1] = vOuter[0].y;
  gl_TessLevelOuter[2] = vOuter[0].z;
  gl_TessLevelOuter[3] = vOuter[0].w;
  gl_TessLevelInner[0] = vInner[0].x;
  gl_TessLevelInner[1] = vInner[0].y;
}
