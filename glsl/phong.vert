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
    out_eye_normal = mat3(draw.normal_matrix) * in_normal;
    gl_Position = clip_position(in_position);
}
