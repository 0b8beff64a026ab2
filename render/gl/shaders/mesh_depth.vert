#version 450 core
// A mesh vertex for the mask (see surface.tese for the clip space): positions
// are relative to the eye, clipFromEye = MaskClipFromWorld * translate(eye).
layout(location = 0) in vec3 position;
uniform mat4 clipFromEye;
void main() {
  gl_Position = clipFromEye * vec4(position, 1.0);
}
