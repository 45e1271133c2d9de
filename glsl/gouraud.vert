#version 450
// Gouraud shading: the lighting model per vertex, colors interpolated across the triangle.
#include "scene.glsl"
#define LIGHTING_IN_VERTEX_STAGE  // see power_near_one in lighting.glsl
#include "lighting.glsl"
#include "interpolation.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 0) INTERPOLATED out vec3 out_color;

void main() {
    vec4 P = draw.model_view * vec4(in_position, 1.0);
    vec3 N = normalize(mat3(draw.normal_matrix) * in_normal);
    out_color = illuminate(P.xyz, N, normalize(-P.xyz), draw.material);
    gl_Position = frame.projection * P;
}
