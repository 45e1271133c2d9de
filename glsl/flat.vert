#version 450
// Flat shading, step 2: one color per triangle, from flat.comp. Drawn without an index buffer:
// vertex i is corner i % 3 of triangle i / 3, pulled from the storage buffers.
#include "scene.glsl"
#include "vertex_pull.glsl"

layout(std430, set = 0, binding = BINDING_TRIANGLE_VALUES) readonly buffer Colors { vec4 triangle_colors[]; };
layout(location = 0) flat out vec3 out_color;

void main() {
    uint t = uint(gl_VertexIndex) / 3u;
    vec3 p = fetch(corner_vertex(t, uint(gl_VertexIndex) % 3u), 0u);
    out_color = triangle_colors[pc.first_triangle + t].rgb;
    gl_Position = frame.projection * (draw.model_view * vec4(p, 1.0));
}
