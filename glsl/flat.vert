#version 450
// Flat shading: one color per triangle. Drawn without an index buffer: vertex i is corner i % 3
// of triangle i / 3, and the shader reads the whole triangle from storage buffers to light it
// once (at the centroid with the face normal, or as the average of its vertices' colors).
#include "scene.glsl"
#include "lighting.glsl"

const uint FLAT_CENTROID = 0u;
const uint FLAT_VERTEX_AVERAGE = 1u;
const uint VERTEX_FLOATS = 6u;  // position xyz, normal xyz

layout(std430, set = 0, binding = 3) readonly buffer Vertices { float vertex_data[]; };
layout(std430, set = 0, binding = 4) readonly buffer Indices { uint index_data[]; };

layout(location = 0) flat out vec3 out_color;

vec3 fetch(uint vertex, uint offset) {
    uint base = vertex * VERTEX_FLOATS + offset;
    return vec3(vertex_data[base], vertex_data[base + 1u], vertex_data[base + 2u]);
}

void main() {
    uint triangle = uint(gl_VertexIndex) / 3u;
    uint corner = uint(gl_VertexIndex) % 3u;
    uint v[3];
    vec3 p[3];
    for (uint k = 0u; k < 3u; ++k) {
        v[k] = uint(int(index_data[pc.first_index + 3u * triangle + k]) + pc.vertex_offset);
        p[k] = fetch(v[k], 0u);
    }
    mat3 normal_matrix = mat3(draw.normal_matrix);
    vec3 color = vec3(0.0);
    if (corner != 0u) {
        // A flat output takes the provoking vertex's value (corner 0 of a triangle list, the
        // Vulkan default), so the other two corners need not light anything.
    } else if (frame.params.z == FLAT_VERTEX_AVERAGE) {
        color = vec3(0.0);
        for (uint k = 0u; k < 3u; ++k) {
            vec3 P = (draw.model_view * vec4(p[k], 1.0)).xyz;
            vec3 N = normalize(normal_matrix * fetch(v[k], 3u));
            color += illuminate(P, N, normalize(-P), draw.material);
        }
        color /= 3.0;
    } else {
        vec3 center = (draw.model_view * vec4((p[0] + p[1] + p[2]) / 3.0, 1.0)).xyz;
        // Face normal in object space, then through the normal matrix like any normal.
        vec3 N = normalize(normal_matrix * cross(p[1] - p[0], p[2] - p[0]));
        color = illuminate(center, N, normalize(-center), draw.material);
    }
    out_color = color;
    gl_Position = frame.projection * (draw.model_view * vec4(p[corner], 1.0));
}
