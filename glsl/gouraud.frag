#version 450
#include "scene.glsl"
#include "interpolation.glsl"

layout(location = 0) INTERPOLATED in vec3 in_color;
#ifdef TWO_SIDED_VARYINGS
layout(location = 1) INTERPOLATED in vec3 in_back_color;  // see gouraud.vert
#endif
layout(location = 0) out vec4 out_color;

void main() {
    vec3 color = in_color;
#ifdef TWO_SIDED_VARYINGS
    if (IS_TWO_SIDED && !gl_FrontFacing) {
        color = in_back_color;
    }
#endif
    out_color = vec4(color, 1.0);  // alpha 1 marks covered pixels
}
