#version 450 core
// Area millimetres to NDC: ndc = mm * scale + offset.
layout(location = 0) in vec2 mm;
uniform vec4 mmToNdc;
void main() { gl_Position = vec4(mm * mmToNdc.xy + mmToNdc.zw, 0.0, 1.0); }
