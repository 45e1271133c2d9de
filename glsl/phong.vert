#version 450
// Phong shading: pass eye-space position and normal on; the fragment shader lights each pixel.
#include "scene.glsl"
#include "interpolation.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 0) INTERPOLATED out vec3 out_eye_position;
layout(location = 1) INTERPOLATED out vec3 out_eye_normal;

void main() {
    vec4 P = draw.model_view * vec4(in_position, 1.0);
    out_eye_position = P.xyz;
    // Unit vertex normals are what Phong interpolates (the reference does the same); under a
    // non-uniform scale the normal matrix gives them different lengths. A zero normal stays
    // zero for the fragment shader's guard.
    vec3 N = mat3(draw.normal_matrix) * in_normal;
    float len = length(N);
    out_eye_normal = len > 0.0 ? N / len : N;
    gl_Position = clip_position(in_position);
}
