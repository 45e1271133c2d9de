#version 450
// The normals view: eye-space position and unit normal on to the fragment shader, as Phong's.
#include "scene.glsl"
#include "interpolation.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 0) INTERPOLATED out vec3 out_eye_position;
layout(location = 1) INTERPOLATED out vec3 out_eye_normal;

void main() {
    out_eye_position = (draw.model_view * vec4(in_position, 1.0)).xyz;
    // Unit vertex normals, interpolated and renormalised per fragment, as Phong lights them.
    vec3 N = mat3(draw.normal_matrix) * in_normal;
    float len = length(N);
    out_eye_normal = len > 0.0 ? N / len : N;
    gl_Position = clip_position(in_position);
}
