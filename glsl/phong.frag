#version 450
#include "scene.glsl"
#include "lighting.glsl"
#include "interpolation.glsl"

layout(location = 0) INTERPOLATED in vec3 in_eye_position;
layout(location = 1) INTERPOLATED in vec3 in_eye_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 V = view_vector(in_eye_position);
    // Interpolation shortens normals: renormalise; where they cancel, face the eye. Two-sided
    // lighting reverses the normal of a triangle seen from behind.
    vec3 N = unit_or(in_eye_normal, V);
    if (IS_TWO_SIDED && !gl_FrontFacing) {
        N = -N;
    }
    out_color = vec4(illuminate(in_eye_position, N, V, draw.material), 1.0);
}
