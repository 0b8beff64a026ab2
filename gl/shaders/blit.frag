#version 450 core
// Draws a texture over the viewport, its top row at the top.
layout(binding = 0) uniform sampler2D image;
in vec2 uv;
out vec4 color;
void main() { color = texture(image, vec2(uv.x, uv.y)); }
