#version 450
// Gouraud shading: the lighting model per vertex, colors interpolated across the triangle.
#include "scene.glsl"
#define LIGHTING_IN_VERTEX_STAGE  // see power_near_one in lighting.glsl
#include "lighting.glsl"
#include "interpolation.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 0) INTERPOLATED out vec3 out_color;
#ifdef TWO_SIDED_VARYINGS
// Two-sided lighting: the vertex lit with its normal reversed, for triangles seen from behind
// (the fragment stage picks by gl_FrontFacing, as GL's two-sided model does). Only in the
// two-sided variant (build.rs): the varying cost a one-sided frame 3 to 7 % on lavapipe.
layout(location = 1) INTERPOLATED out vec3 out_back_color;
#endif

void main() {
    vec4 P = draw.model_view * vec4(in_position, 1.0);
    vec3 N = normalize(mat3(draw.normal_matrix) * in_normal);
    vec3 V = view_vector(P.xyz);
    out_color = illuminate(P.xyz, N, V, draw.material);
#ifdef TWO_SIDED_VARYINGS
    out_back_color = IS_TWO_SIDED ? illuminate(P.xyz, -N, V, draw.material) : vec3(0.0);
#endif
    // As Phong's (scene.glsl): the adaptive mode draws both, and their shared edges must meet.
    gl_Position = clip_position(in_position);
}
