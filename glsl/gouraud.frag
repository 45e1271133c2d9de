#version 450
#include "scene.glsl"
#include "interpolation.glsl"

layout(location = 0) INTERPOLATED in vec3 in_color;
layout(location = 1) INTERPOLATED in vec3 in_back_color;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 color = IS_TWO_SIDED && !gl_FrontFacing ? in_back_color : in_color;
    out_color = vec4(color, 1.0);  // alpha 1 marks covered pixels
}
