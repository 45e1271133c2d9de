#version 450
#include "interpolation.glsl"

layout(location = 0) INTERPOLATED in vec3 in_color;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(in_color, 1.0);  // alpha 1 marks covered pixels
}
