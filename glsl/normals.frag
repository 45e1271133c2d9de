#version 450
// The normals view, unlit: the interpolated unit eye-space normal n as the color n·0.5 + 0.5
// (x to red, y to green, z to blue; a surface facing the camera is (0.5, 0.5, 1)). The normal
// is the one Phong mode lights, before two-sided lighting would turn it.
#include "scene.glsl"
#include "lighting.glsl"
#include "interpolation.glsl"

layout(location = 0) INTERPOLATED in vec3 in_eye_position;
layout(location = 1) INTERPOLATED in vec3 in_eye_normal;
layout(location = 0) out vec4 out_color;

void main() {
    // Where the interpolated normals cancel, face the eye (as Phong does).
    vec3 N = unit_or(in_eye_normal, view_vector(in_eye_position));
    out_color = vec4(N * 0.5 + 0.5, 1.0);
}
