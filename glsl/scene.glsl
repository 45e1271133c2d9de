#extension GL_EXT_control_flow_attributes : require  // [[unroll]] over the light loops
// Scene data shared by every pipeline: descriptor set 0 and the per-draw push constants.
// Layouts match src/gpu/upload.rs (std140 for the uniform block, std430 for storage buffers).

struct Light {
    vec4 position;     // xyz: eye-space position (point, spot); w: kind (LIGHT_*)
    vec4 direction;    // xyz: eye-space unit direction the light travels; w: cos(spot cutoff)
    vec4 ambient;      // rgb; w: spot exponent
    vec4 diffuse;      // rgb; w: cos(spot's inner cone): soft edge where above cos(cutoff)
    vec4 specular;     // rgb
    vec4 attenuation;  // a, b, c of 1/(a + b·d + c·d²); w: largest f_att (1 when clamped)
    vec4 flap_lo;      // Warn: xyz: flaps' lower bounds, relative to the camera on world axes
    vec4 flap_hi;      // Warn: xyz: upper bounds (±FLT_MAX where an axis has no flap)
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

// Binding numbers, light-kind and parameter codes, and the specialization constants, from the
// Rust definitions in src/interface.rs (build.rs generates this header).
#include "interface.glsl"

layout(std140, set = 0, binding = BINDING_FRAME) uniform Frame {
    mat4 projection;
    mat4 eye_to_world;     // upper 3x3: eye-space vectors onto world axes (Warn's flaps)
    vec4 global_ambient;   // rgb
    vec4 depth_cue_color;  // rgb: I_dc
    vec4 depth_cue;        // front z_f, back z_b (eye-space depths), s_f, s_b
    uvec4 params;          // x: light count, y: specular model, z: flat method, w: overflow
    uvec4 model;           // x: light ambient constant, y: two-sided, z: infinite viewer,
                           // w: orthographic camera
    vec4 adaptive;         // x: the adaptive mode's tolerance, in color units
} frame;

// One slice of an object (src/gpu/slices.rs), in elements from the start of the storage
// windows its descriptor set binds: the windows keep each binding within maxStorageBufferRange.
// Read by the passes that pull triangles from storage (compute passes, pulled draws); an
// indexed draw takes its slice from vkCmdDrawIndexed instead.
layout(push_constant) uniform PushConstants {
    uint first_index;     // where this slice's triangles start in the index window
    int vertex_offset;    // added to every index, within the vertex window
    uint triangle_count;  // triangles in this slice
    uint first_triangle;  // this slice's first slot in the per-triangle window
} pc;

const bool USE_ATTENUATION = GENERIC || ATTENUATION;
const bool USE_SPECULAR = GENERIC || SPECULAR;
const bool USE_SPOT_FALLOFF = GENERIC || SPOT_FALLOFF;
const bool USE_EMISSION = GENERIC || EMISSION;
const bool USE_AMBIENT = GENERIC || AMBIENT;
const bool USE_WARN_FLAPS = GENERIC || WARN_FLAPS;
const bool USE_WARN_CONES = GENERIC || WARN_CONES;
const bool USE_DEPTH_CUE = GENERIC || DEPTH_CUE;
const bool USE_SOFT_SPOT = GENERIC || SOFT_SPOT;
// Model choices: the generic path reads them from the frame, a specialised one has them folded.
#define LIGHT_AMBIENT_IS_CONSTANT (GENERIC ? frame.model.x != 0u : LIGHT_AMBIENT_CONSTANT)
#define IS_TWO_SIDED (GENERIC ? frame.model.y != 0u : TWO_SIDED)
#define IS_INFINITE_VIEWER (GENERIC ? frame.model.z != 0u : INFINITE_VIEWER)

// Uniform buffers, not storage buffers: every fragment reads the same lights and material, and
// llvmpipe (like GPUs) serves uniform blocks from a fast constant path (measured in
// BENCHMARKS.md). The draw's block is bound with a dynamic offset per draw.
layout(std140, set = 0, binding = BINDING_LIGHTS) uniform Lights { Light lights[LIGHT_CAPACITY]; };
layout(std140, set = 0, binding = BINDING_DRAWS) uniform DrawBlock { Draw draw; };

// Object space to clip space. `precise` forbids FMA contraction and reassociation, so the
// depth pre-pass (floor.vert) and Phong and quadratic compute bit-identical depths and the
// GREATER_OR_EQUAL test (reversed Z) after the pre-pass keeps exactly the visible surface.
vec4 clip_position(vec3 p) {
    precise vec4 clip = frame.projection * (draw.model_view * vec4(p, 1.0));
    return clip;
}
