#version 450 core
// The paper: a quad over `rect` (NDC left, bottom, right, top), uv from its top left.
uniform vec4 rect;
out vec2 uv;
void main() {
  vec2 c = vec2(gl_VertexID & 1, (gl_VertexID >> 1) & 1);
  uv = vec2(c.x, 1.0 - c.y);
  gl_Position = vec4(mix(rect.xy, rect.zw, c), 0.0, 1.0);
}
