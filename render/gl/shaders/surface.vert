#version 450 core
// One GL patch per (sub-)rectangle of a knot-span patch (see surface_mask.cc).
layout(location = 0) in ivec2 inPatch;   // knot span (pu, pv)
layout(location = 1) in vec4 inRect;     // (u0, u1, v0, v1) within the span, 0..1
layout(location = 2) in vec4 inOuter;    // edge levels: u = u0, v = v0, u = u1, v = v1
layout(location = 3) in vec2 inInner;    // levels along u and v
flat out ivec2 vPatch;
out vec4 vRect;
out vec4 vOuter;
out vec2 vInner;
void main() {
  vPatch = inPatch;
  vRect = inRect;
  vOuter = inOuter;
  vInner = inInner;
}
