#version 450
// Flat shading, step 1: one dispatch per slice of an object (src/gpu/slices.rs: within
// maxComputeWorkGroupCount); one invocation per triangle lights it once, at its centroid with
// its face normal, or as the average of its three vertices' colors, and stores the color.
// (Lighting in the vertex shader would light each triangle three times, under divergent
// control flow: measured about 5× slower on lavapipe.)
#include "scene.glsl"
#include "lighting.glsl"
#include "vertex_pull.glsl"

layout(local_size_x = FLAT_GROUP_SIZE) in;
layout(std430, set = 0, binding = BINDING_TRIANGLE_VALUES) writeonly buffer Colors { vec4 triangle_colors[]; };

void main() {
    uint t = gl_GlobalInvocationID.x;
    if (t >= pc.triangle_count) return;
    uint v[3];
    vec3 p[3];
    for (uint k = 0u; k < 3u; ++k) {
        v[k] = corner_vertex(t, k);
        p[k] = fetch(v[k], 0u);
    }
    mat3 normal_matrix = mat3(draw.normal_matrix);
    // Two-sided lighting reverses the normal of a triangle seen from behind, which the fragment
    // stages learn from gl_FrontFacing (its winding on screen); here, from the same winding in
    // eye space, seen from the eye at the origin, or along −z for an orthographic camera.
    float side = 1.0;
    if (IS_TWO_SIDED) {
        vec3 e0 = (draw.model_view * vec4(p[0], 1.0)).xyz;
        vec3 e1 = (draw.model_view * vec4(p[1], 1.0)).xyz;
        vec3 e2 = (draw.model_view * vec4(p[2], 1.0)).xyz;
        vec3 ray = frame.model.w != 0u ? vec3(0.0, 0.0, -1.0) : e0;
        side = dot(cross(e1 - e0, e2 - e0), ray) > 0.0 ? -1.0 : 1.0;
    }
    vec3 color = vec3(0.0);
    if (frame.params.z == FLAT_VERTEX_AVERAGE) {
        for (uint k = 0u; k < 3u; ++k) {
            vec3 P = (draw.model_view * vec4(p[k], 1.0)).xyz;
            vec3 N = side * normalize(normal_matrix * fetch(v[k], 3u));
            color += illuminate(P, N, view_vector(P), draw.material);
        }
        color /= 3.0;
    } else {
        vec3 center = (draw.model_view * vec4((p[0] + p[1] + p[2]) / 3.0, 1.0)).xyz;
        // Face normal in object space, turned to agree with the vertex normals (the file's or
        // generated ones), so a mesh wound clockwise is not lit from inside; then through the
        // normal matrix like any normal. A zero-area triangle (never rasterised) faces the eye
        // rather than store NaN.
        vec3 face = cross(p[1] - p[0], p[2] - p[0]);
        vec3 vertex_sum = fetch(v[0], 3u) + fetch(v[1], 3u) + fetch(v[2], 3u);
        if (dot(face, vertex_sum) < 0.0) {
            face = -face;
        }
        vec3 V = view_vector(center);
        vec3 N = unit_or(side * (normal_matrix * face), V);
        color = illuminate(center, N, V, draw.material);
    }
    triangle_colors[pc.first_triangle + t] = vec4(color, 1.0);
}
