#extension GL_EXT_control_flow_attributes : require  // [[unroll]] over the light loops
// Scene data shared by every pipeline: descriptor set 0 and the per-draw push constants.

// Binding numbers, light-kind and parameter codes and the specialization constants (from
// src/interface.rs), then the structs Light, Material and Draw, the uniform block `frame` and
// the push constants `pc` (from src/blocks.rs): build.rs generates this header.
#include "interface.glsl"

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
