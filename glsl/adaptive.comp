#version 450
// Adaptive shading, step 1: one invocation per triangle bounds how far Gouraud's color can be
// from Phong's inside it (criterion.glsl) and sorts it: within the tolerance into Gouraud's
// index list, otherwise into Phong's. Each triangle keeps its slot in both lists, so the lists
// and the image do not depend on the order the invocations run in; the other list's slot gets
// a zero-area triangle (its first corner three times), which the rasteriser drops.
#include "scene.glsl"
#include "lighting.glsl"
#include "criterion.glsl"
#include "vertex_pull.glsl"

layout(local_size_x = FLAT_GROUP_SIZE) in;
// x: the bound (color units), y: 1 where the triangle is shaded per fragment. Read back by
// Renderer::adaptive_bounds.
layout(std430, set = 0, binding = BINDING_TRIANGLE_VALUES) writeonly buffer Bounds { vec4 triangle_bounds[]; };
layout(std430, set = 0, binding = BINDING_PER_VERTEX_LIST) writeonly buffer GouraudList { uint gouraud_indices[]; };
layout(std430, set = 0, binding = BINDING_PER_FRAGMENT_LIST) writeonly buffer PhongList { uint phong_indices[]; };

void main() {
    uint t = gl_GlobalInvocationID.x;
    if (t >= pc.triangle_count) return;
    uint raw[3];
    vec3 p[3];
    vec3 n[3];
    mat3 normal_matrix = mat3(draw.normal_matrix);
    for (uint k = 0u; k < 3u; ++k) {
        raw[k] = index_data[pc.first_index + 3u * t + k];
        uint v = uint(int(raw[k]) + pc.vertex_offset);
        p[k] = (draw.model_view * vec4(fetch(v, 0u), 1.0)).xyz;
        n[k] = normalize(normal_matrix * fetch(v, 3u));
    }
    // Two-sided lighting reverses the normals of a triangle seen from behind, decided by its
    // winding as seen from the eye (flat.comp does the same).
    if (IS_TWO_SIDED) {
        vec3 ray = frame.model.w != 0u ? vec3(0.0, 0.0, -1.0) : p[0];
        if (dot(cross(p[1] - p[0], p[2] - p[0]), ray) > 0.0) {
            for (uint k = 0u; k < 3u; ++k) n[k] = -n[k];
        }
    }
    float bound = gouraud_error_bound(p, n, draw.material);
    bool per_fragment = !(bound <= frame.adaptive.x);  // NaN: per fragment
    uint slot = pc.first_index + 3u * t;
    for (uint k = 0u; k < 3u; ++k) {
        gouraud_indices[slot + k] = per_fragment ? raw[0] : raw[k];
        phong_indices[slot + k] = per_fragment ? raw[k] : raw[0];
    }
    triangle_bounds[pc.first_triangle + t] = vec4(bound, per_fragment ? 1.0 : 0.0, 0.0, 0.0);
}
