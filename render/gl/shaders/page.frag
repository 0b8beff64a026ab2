#version 450 core
// The page from its coverage texture (red channel): black ink on white paper.
layout(binding = 0) uniform sampler2D coverage;
in vec2 uv;
out vec4 color;
void main() {
  float c = texture(coverage, uv).r;
  color = vec4(vec3(1.0 - c), 1.0);
}
