#version 450 core
// The ink canvas (0 = ink) on white paper, mipmapped for any scale.
layout(binding = 0) uniform sampler2D ink;
in vec2 uv;
out vec4 color;
void main() {
  float v = texture(ink, uv).r;
  color = vec4(v, v, v, 1.0);
}
