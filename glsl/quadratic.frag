#version 450
// Quadratic normal interpolation, step 2: evaluate the triangle's normal field at this
// fragment's barycentrics (w, u, v) and light it:
// N = n200 w² + n020 u² + n002 v² + h110 w u + h011 u v + h101 w v, renormalised.
#include "scene.glsl"
#include "lighting.glsl"
#include "interpolation.glsl"

layout(location = 0) INTERPOLATED in vec3 in_eye_position;
layout(location = 1) INTERPOLATED in vec3 in_barycentric;
layout(location = 2) flat in vec3 in_field[6];
layout(location = 0) out vec4 out_color;

void main() {
    vec3 b = in_barycentric;
    vec3 N = in_field[0] * (b.x * b.x) + in_field[1] * (b.y * b.y) + in_field[2] * (b.z * b.z)
        + in_field[3] * (b.x * b.y) + in_field[4] * (b.y * b.z) + in_field[5] * (b.z * b.x);
    vec3 V = view_vector(in_eye_position);
    N = unit_or(N, V);  // a field that cancels faces the eye, as in Phong mode
    if (IS_TWO_SIDED && !gl_FrontFacing) {
        N = -N;
    }
    out_color = vec4(illuminate(in_eye_position, N, V, draw.material), 1.0);
}
