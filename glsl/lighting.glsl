// The classic local illumination model: the one GPU implementation. Mirrors
// src/reference/lighting.rs line by line; keep the two in step.
//
// I = ke + ka·Ia + Σ_i f_att,i · spot_i · (ka·Ia,i + kd·Id,i·max(N·L,0) + ks·Is,i·S)
// (with light_ambient = "constant", ka·Ia,i stands outside f_att,i · spot_i), evaluated in eye space, per RGB channel; then overflow handling (clamp, or scale by the
// largest channel) and depth cueing.
//
// The USE_* switches and light counts are specialization constants (scene.glsl): a term the
// scene does not need is a constant `false` and the driver's compiler removes it.

// Guards, mirrored in src/reference/lighting.rs (issue 5, STABILITY.md). The specular term is
// off exactly where N·L ≤ 0, as the model says: no threshold (a light exactly in a surface's
// plane sits on the model's own discontinuity there, which STABILITY.md explains).
// Smallest attenuation denominator: with a = 0, c·d² → 0 as d → 0 and 1/(a + b·d + c·d²) is
// infinite; 1e20 keeps every product finite in f32 (colors are capped at 1e6 on load).
const float ATTENUATION_MIN_DENOMINATOR = 1e-20;
// A vector shorter than this has no usable direction (a cancelled normal sum, L + V = 0).
const float MIN_DIRECTION_LENGTH = 1e-6;

// x^e for x = 1 − u, from u ≥ 0, which the callers get without cancellation (u = |A − B|²/2
// for unit A, B): near x = 1, where a high exponent's highlight lives, x itself is within a
// few f32 ulps of 1 and pow(x, e) would lose e·ε of its value. Conventions: e = 0 gives 1 (a
// constant term), x ≤ 0 (u ≥ 1) gives 0 otherwise.
float power_near_one(float u, float e) {
    if (e == 0.0) return 1.0;
    if (u >= 1.0) return 0.0;
#ifdef LIGHTING_IN_VERTEX_STAGE
    // Mesa 22.3's lavapipe leaks ~270 KB per frame when a vertex shader evaluates the series
    // below (tests/soak.rs measures it); vertex lighting (Gouraud) uses pow(1 − u, e), whose
    // rounding of 1 − u costs up to e·3e-8 of the value, only at vertices that sit in a
    // highlight of e ≥ 1e4 (STABILITY.md).
    return pow(1.0 - u, e);
#else
    // log(1 − u) without cancellation (GLSL has no log1p): its series where u is small.
    float log_x = u < 1e-3 ? -u * (1.0 + u * (0.5 + u * (1.0 / 3.0))) : log(1.0 - u);
    return exp(e * log_x);
#endif
}

// |a − b|²/2 = 1 − a·b for unit a and b, computed without cancellation near a·b = 1.
float gap(vec3 a, vec3 b) {
    vec3 d = a - b;
    return 0.5 * dot(d, d);
}

// `v` scaled to unit length, or `fallback` where `v` is too short to have a direction (normals
// that cancel across a triangle, the face normal of a zero-area one).
vec3 unit_or(vec3 v, vec3 fallback) {
    float len = length(v);
    return len >= MIN_DIRECTION_LENGTH ? v / len : fallback;
}

// The unit view vector at eye-space point P: towards the eye (a local viewer), or along the
// view axis everywhere (an infinite viewer).
vec3 view_vector(vec3 P) {
    return IS_INFINITE_VIEWER ? vec3(0.0, 0.0, 1.0) : normalize(-P);
}

// A spot's edge factor at cos γ (src/scene/light.rs, spot_edge): 1 inside the inner cone, 0
// outside the cutoff, smoothstep between; equal cosines give the hard edge.
float spot_edge(float cos_angle, float cos_outer, float cos_inner) {
    if (USE_SOFT_SPOT && cos_inner > cos_outer) {
        float t = clamp((cos_angle - cos_outer) / (cos_inner - cos_outer), 0.0, 1.0);
        return t * t * (3.0 - 2.0 * t);
    }
    return cos_angle >= cos_outer ? 1.0 : 0.0;
}

// One light's term; `kind` is a literal in the specialised loops, so its branches fold away.
vec3 light_term(Light light, uint kind, vec3 P, vec3 N, vec3 V, Material m) {
    vec3 L;
    float f_att = 1.0;
    float spot = 1.0;
    if (kind == LIGHT_DIRECTIONAL) {
        L = -light.direction.xyz;
    } else {
        vec3 to_light = light.position.xyz - P;
        float d = length(to_light);
        // A light exactly at P has no direction; treat it as head-on rather than divide by 0.
        L = d > 0.0 ? to_light / d : N;
        if (USE_ATTENUATION) {
            vec4 k = light.attenuation;
            float denominator = max(k.x + k.y * d + k.z * d * d, ATTENUATION_MIN_DENOMINATOR);
            f_att = min(1.0 / denominator, k.w);
        }
        if (kind == LIGHT_SPOT || kind == LIGHT_WARN) {
            // cos γ, γ the angle between −L and the light's axis; 1 − cos γ = |L + axis|²/2.
            float cos_angle = dot(-L, light.direction.xyz);
            float falloff = USE_SPOT_FALLOFF
                ? power_near_one(gap(-L, light.direction.xyz), light.ambient.w)
                : 1.0;
            if (kind == LIGHT_SPOT) {
                spot = falloff * spot_edge(cos_angle, light.direction.w, light.diffuse.w);
            } else if (USE_WARN_CONES) {
                spot = cos_angle >= light.direction.w ? falloff : 0.0;
            } else {
                spot = falloff;
            }
        }
        if (kind == LIGHT_WARN && USE_WARN_FLAPS) {
            vec3 q = mat3(frame.eye_to_world) * P;
            if (any(lessThan(q, light.flap_lo.xyz)) || any(greaterThan(q, light.flap_hi.xyz))) {
                spot = 0.0;
            }
        }
    }
    float n_dot_l = dot(N, L);
    vec3 term = m.kd.rgb * light.diffuse.rgb * max(n_dot_l, 0.0);
    if (USE_SPECULAR && n_dot_l > 0.0) {
        float shininess = m.ka.w;
        bool blinn = GENERIC ? frame.params.y == SPECULAR_BLINN : BLINN;
        float S = 0.0;
        if (blinn) {
            // L = −V (light straight behind the point) leaves H undefined: no highlight.
            vec3 sum = L + V;
            float len = length(sum);
            if (len >= MIN_DIRECTION_LENGTH) {
                S = power_near_one(gap(N, sum / len), shininess);
            }
        } else {
            vec3 R = 2.0 * n_dot_l * N - L;
            S = power_near_one(gap(R, V), shininess);
        }
        term += m.ks.rgb * light.specular.rgb * S;
    }
    vec3 ambient = USE_AMBIENT ? m.ka.rgb * light.ambient.rgb : vec3(0.0);
    if (LIGHT_AMBIENT_IS_CONSTANT) {
        return ambient + f_att * spot * term;
    }
    return f_att * spot * (ambient + term);
}

// How a specialised pipeline loops over each kind's lights (a constant trip count either way):
// unrolled, with no loop overhead per frame, unless the scene has more than UNROLLED_LIGHTS of a
// kind; then build.rs's `-looped` variant keeps the loops, since unrolling 64 lights took 4 to
// 20 s to compile cold, against under 1 s as a loop (BENCHMARKS.md, "light loops"). A compile-
// time choice, not a branch on a constant, so neither variant carries the other's code.
#ifdef LOOPED_LIGHTS
#define LIGHT_LOOP [[dont_unroll]]
#else
#define LIGHT_LOOP [[unroll]]
#endif

// The `count` lights of one kind from lights[first], added to `color` in order.
void add_lights(inout vec3 color, uint kind, uint first, uint count, vec3 P, vec3 N, vec3 V,
                Material m) {
    LIGHT_LOOP for (uint i = 0u; i < count; ++i) {
        color += light_term(lights[first + i], kind, P, N, V, m);
    }
}

// P: eye-space point, N: unit normal, V: unit vector from P to the eye.
vec3 illuminate(vec3 P, vec3 N, vec3 V, Material m) {
    vec3 color = vec3(0.0);
    if (USE_EMISSION) {
        color += m.ke.rgb;
    }
    if (USE_AMBIENT) {
        color += m.ka.rgb * frame.global_ambient.rgb;
    }
    if (GENERIC) {
        uint count = frame.params.x;
        for (uint i = 0u; i < count; ++i) {
            color += light_term(lights[i], uint(lights[i].position.w), P, N, V, m);
        }
    } else {
        // Lights are uploaded sorted by kind: points, then directional, spots, Warn.
        add_lights(color, LIGHT_POINT, 0u, POINT_LIGHTS, P, N, V, m);
        add_lights(color, LIGHT_DIRECTIONAL, POINT_LIGHTS, DIRECTIONAL_LIGHTS, P, N, V, m);
        add_lights(color, LIGHT_SPOT, POINT_LIGHTS + DIRECTIONAL_LIGHTS, SPOT_LIGHTS, P, N, V, m);
        add_lights(color, LIGHT_WARN, POINT_LIGHTS + DIRECTIONAL_LIGHTS + SPOT_LIGHTS,
                   WARN_LIGHTS, P, N, V, m);
    }
    bool scales = GENERIC ? frame.params.w == OVERFLOW_SCALE : OVERFLOW_SCALES;
    if (scales) {
        float largest = max(color.r, max(color.g, color.b));
        if (largest > 1.0) {
            color /= largest;
        }
    }
    color = clamp(color, 0.0, 1.0);
    if (USE_DEPTH_CUE) {
        // s0 linear in eye-space depth between the front and back planes, clamped outside.
        vec4 cue = frame.depth_cue;
        float t = clamp((-P.z - cue.x) / (cue.y - cue.x), 0.0, 1.0);
        float s0 = cue.z + t * (cue.w - cue.z);
        color = s0 * color + (1.0 - s0) * frame.depth_cue_color.rgb;
    }
    return color;
}
