// Scene data shared by every pipeline: descriptor set 0 and the per-draw push constants.
// Layouts match src/gpu/upload.rs (std140 for the uniform block, std430 for storage buffers).

struct Light {
    vec4 position;     // xyz: eye-space position (point, spot); w: kind (LIGHT_*)
    vec4 direction;    // xyz: eye-space unit direction the light travels; w: cos(spot cutoff)
    vec4 ambient;      // rgb; w: spot exponent
    vec4 diffuse;      // rgb
    vec4 specular;     // rgb
    vec4 attenuation;  // a, b, c of 1/(a + b·d + c·d²)
};

struct Material {
    vec4 ka;  // rgb; w: shininess e
    vec4 kd;
    vec4 ks;
    vec4 ke;  // emission
};

struct Draw {
    mat4 model_view;     // object -> eye space
    mat4 normal_matrix;  // upper 3x3: inverse transpose of model_view (up to scale)
    Material material;
};

const uint LIGHT_POINT = 0u;
const uint LIGHT_DIRECTIONAL = 1u;
const uint LIGHT_SPOT = 2u;
const uint SPECULAR_PHONG = 0u;
const uint SPECULAR_BLINN = 1u;

layout(std140, set = 0, binding = 0) uniform Frame {
    mat4 projection;
    vec4 global_ambient;  // rgb
    uvec4 params;         // x: light count, y: specular model, z: flat method
} frame;

layout(std430, set = 0, binding = 1) readonly buffer Lights { Light lights[]; };
layout(std430, set = 0, binding = 2) readonly buffer Draws { Draw draws[]; };

layout(push_constant) uniform PushConstants {
    uint draw_index;
    uint first_index;    // flat mode: where this draw's triangles start in the index buffer
    int vertex_offset;   // flat mode: added to every index
} pc;
