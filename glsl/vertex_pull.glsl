// Vertices and indices as storage buffers, for the modes that fetch their triangle's corners
// themselves (flat, quadratic) and draw without an index buffer.

const uint VERTEX_FLOATS = 6u;  // position xyz, normal xyz

layout(std430, set = 0, binding = BINDING_VERTICES) readonly buffer Vertices { float vertex_data[]; };
layout(std430, set = 0, binding = BINDING_INDICES) readonly buffer Indices { uint index_data[]; };

vec3 fetch(uint vertex, uint offset) {
    uint base = vertex * VERTEX_FLOATS + offset;
    return vec3(vertex_data[base], vertex_data[base + 1u], vertex_data[base + 2u]);
}

// The vertex index, within the vertex window, of corner k of this slice's triangle t.
uint corner_vertex(uint t, uint k) {
    return uint(int(index_data[pc.first_index + 3u * t + k]) + pc.vertex_offset);
}
