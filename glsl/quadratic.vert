#version 450
// Quadratic normal interpolation (van Overveld & Wyvill 1997), step 1: each vertex fetches its
// whole triangle, builds the triangle's quadratic normal field in eye space and passes its six
// coefficients on `flat`, with a barycentric coordinate for the rasteriser to interpolate.
// Drawn without an index buffer, like flat mode: vertex i is corner i % 3 of triangle i / 3.
// Mirrors src/reference/quadratic.rs.
#include "scene.glsl"
#include "vertex_pull.glsl"
#include "interpolation.glsl"

layout(location = 0) INTERPOLATED out vec3 out_eye_position;
layout(location = 1) INTERPOLATED out vec3 out_barycentric;
// n200, n020, n002 (the corners' unit normals), then h110, h011, h101 (the mid-edge vectors).
// With the two above, 8 locations (at most 32 components): within the 64 that every Vulkan
// device accepts (maxFragmentInputComponents; lavapipe has 128).
layout(location = 2) flat out vec3 out_field[6];

// The mid-edge vector of edge i-j: Ni + Nj mirrored in the plane normal to the edge, that is
// Ni + Nj - v·(Pj - Pi) with v = 2 (Pj - Pi)·(Ni + Nj) / |Pj - Pi|² (written with the unit edge
// direction, so a short edge cannot overflow). Deliberately not normalised: the field's normal
// at the edge's midpoint, (Ni + Nj + h)/4, is then perpendicular to the edge, and where Ni and
// Nj are symmetric about the edge (a sphere) the field is exactly linear interpolation.
// Ni = -Nj gives h = 0: that edge adds nothing and nothing divides by zero.
vec3 mid_edge(vec3 Pi, vec3 Pj, vec3 Ni, vec3 Nj) {
    vec3 s = Ni + Nj;
    vec3 e = Pj - Pi;
    float len = length(e);
    // A zero-length edge has no direction to mirror in: keep the plain sum.
    if (len == 0.0) return s;
    vec3 d = e / len;
    return s - 2.0 * dot(s, d) * d;
}

void main() {
    uint t = uint(gl_VertexIndex) / 3u;
    uint k = uint(gl_VertexIndex) % 3u;
    mat3 normal_matrix = mat3(draw.normal_matrix);
    vec3 P[3];
    vec3 N[3];
    for (uint c = 0u; c < 3u; ++c) {
        uint v = corner_vertex(t, c);
        P[c] = (draw.model_view * vec4(fetch(v, 0u), 1.0)).xyz;
        N[c] = normalize(normal_matrix * fetch(v, 3u));
        out_field[c] = N[c];
    }
    out_field[3] = mid_edge(P[0], P[1], N[0], N[1]);
    out_field[4] = mid_edge(P[1], P[2], N[1], N[2]);
    out_field[5] = mid_edge(P[2], P[0], N[2], N[0]);
    out_eye_position = P[k];
    out_barycentric = vec3(k == 0u ? 1.0 : 0.0, k == 1u ? 1.0 : 0.0, k == 2u ? 1.0 : 0.0);
    // The same f32 object position and `precise` transform as the depth pre-pass (floor.vert).
    gl_Position = clip_position(fetch(corner_vertex(t, k), 0u));
}
