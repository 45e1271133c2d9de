// Scene data shared by every pipeline: descriptor set 0 and the per-draw push constants.
// Layouts match src/gpu/upload.rs (std140 for the uniform block, std430 for storage buffers).

struct Light {
    vec4 position;     // xyz: eye-space position (point, spot); w: kind (LIGHT_*)
    vec4 direction;    // xyz: eye-space unit direction the light travels; w: cos(spot cutoff)
    vec4 ambient;      // rgb; w: spot exponent
    vec4 diffuse;      // rgb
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

const uint LIGHT_POINT = 0u;
const uint LIGHT_DIRECTIONAL = 1u;
const uint LIGHT_SPOT = 2u;
const uint LIGHT_WARN = 3u;
const uint SPECULAR_PHONG = 0u;
const uint SPECULAR_BLINN = 1u;
const uint OVERFLOW_SCALE = 1u;

layout(std140, set = 0, binding = 0) uniform Frame {
    mat4 projection;
    mat4 eye_to_world;     // upper 3x3: eye-space vectors onto world axes (Warn's flaps)
    vec4 global_ambient;   // rgb
    vec4 depth_cue_color;  // rgb: I_dc
    vec4 depth_cue;        // front z_f, back z_b (eye-space depths), s_f, s_b
    uvec4 params;          // x: light count, y: specular model, z: flat method, w: overflow
} frame;

layout(push_constant) uniform PushConstants {
    uint first_index;     // flat, quadratic: where this draw's triangles start in the index buffer
    int vertex_offset;    // flat, quadratic: added to every index
    uint triangle_count;  // flat, quadratic: triangles in this draw
} pc;

// Specialization constants (src/features.rs): each pipeline is compiled for its scene. The
// defaults are the generic path: every feature on, one loop over the runtime light count.
layout(constant_id = 0) const bool GENERIC = true;
layout(constant_id = 1) const uint POINT_LIGHTS = 0u;        // lights[0 .. P)
layout(constant_id = 2) const uint DIRECTIONAL_LIGHTS = 0u;  // lights[P .. P+D)
layout(constant_id = 3) const uint SPOT_LIGHTS = 0u;         // lights[P+D .. P+D+S)
layout(constant_id = 4) const bool ATTENUATION = true;
layout(constant_id = 5) const bool SPECULAR = true;
layout(constant_id = 6) const bool BLINN = false;
layout(constant_id = 7) const bool SPOT_FALLOFF = true;
layout(constant_id = 8) const bool EMISSION = true;
layout(constant_id = 9) const bool AMBIENT = true;
// Size of the lights array: the scene's light count when specialised, the renderer's maximum
// for the generic path.
layout(constant_id = 10) const uint LIGHT_CAPACITY = 1u;
layout(constant_id = 11) const uint WARN_LIGHTS = 0u;  // lights[P+D+S .. P+D+S+W)
layout(constant_id = 12) const bool WARN_FLAPS = true;
layout(constant_id = 13) const bool WARN_CONES = true;
layout(constant_id = 14) const bool DEPTH_CUE = true;
layout(constant_id = 15) const bool OVERFLOW_SCALES = false;

const bool USE_ATTENUATION = GENERIC || ATTENUATION;
const bool USE_SPECULAR = GENERIC || SPECULAR;
const bool USE_SPOT_FALLOFF = GENERIC || SPOT_FALLOFF;
const bool USE_EMISSION = GENERIC || EMISSION;
const bool USE_AMBIENT = GENERIC || AMBIENT;
const bool USE_WARN_FLAPS = GENERIC || WARN_FLAPS;
const bool USE_WARN_CONES = GENERIC || WARN_CONES;
const bool USE_DEPTH_CUE = GENERIC || DEPTH_CUE;

// Uniform buffers, not storage buffers: every fragment reads the same lights and material, and
// llvmpipe (like GPUs) serves uniform blocks from a fast constant path (measured in
// BENCHMARKS.md). The draw's block is bound with a dynamic offset per draw.
layout(std140, set = 0, binding = 1) uniform Lights { Light lights[LIGHT_CAPACITY]; };
layout(std140, set = 0, binding = 2) uniform DrawBlock { Draw draw; };

// Object space to clip space. `precise` forbids FMA contraction and reassociation, so the
// depth pre-pass (floor.vert) and Phong and quadratic compute bit-identical depths and the
// GREATER_OR_EQUAL test (reversed Z) after the pre-pass keeps exactly the visible surface.
vec4 clip_position(vec3 p) {
    precise vec4 clip = frame.projection * (draw.model_view * vec4(p, 1.0));
    return clip;
}
