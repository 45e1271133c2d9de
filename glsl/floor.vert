#version 450
// The floor: the same geometry with no lighting at all (transform, rasterise, depth test,
// one constant color), so the benchmark can state every mode's cost relative to it.
#include "scene.glsl"

layout(location = 0) in vec3 in_position;

void main() {
    gl_Position = clip_position(in_position);
}
