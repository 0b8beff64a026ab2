#version 450 core
// The page from its coverage texture (red channel): black ink on white
// paper; a colour page holds what the inks absorb per channel (rgb).
layout(binding = 0) uniform sampler2D coverage;
uniform bool colour;
in vec2 uv;
out vec4 color;
void main() {
  vec4 t = texture(coverage, uv);
  color = vec4(colour ? vec3(1.0) - t.rgb : vec3(1.0 - t.r), 1.0);
}
