// The classic local illumination model: the one GPU implementation. Mirrors
// src/reference/lighting.rs line by line; keep the two in step.
//
// I = ke + ka·Ia + Σ_i f_att,i · spot_i · (ka·Ia,i + kd·Id,i·max(N·L,0) + ks·Is,i·S)
// evaluated in eye space, per RGB channel; then overflow handling (clamp, or scale by the
// largest channel) and depth cueing.
//
// The USE_* switches and light counts are specialization constants (scene.glsl): a term the
// scene does not need is a constant `false` and the driver's compiler removes it.

// x^e with the conventions the model needs: e = 0 gives 1 (a constant term, also for x = 0),
// and x ≤ 0 gives 0 otherwise (GLSL's pow is undefined for x < 0, and for x = 0, e ≤ 0).
float specular_power(float x, float e) {
    if (e == 0.0) return 1.0;
    return x > 0.0 ? pow(x, e) : 0.0;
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
            f_att = min(1.0 / (k.x + k.y * d + k.z * d * d), k.w);
        }
        if (kind == LIGHT_SPOT || kind == LIGHT_WARN) {
            // cos γ, γ the angle between −L and the light's axis.
            float cos_angle = dot(-L, light.direction.xyz);
            float falloff = USE_SPOT_FALLOFF ? specular_power(cos_angle, light.ambient.w) : 1.0;
            bool cone = kind == LIGHT_SPOT || USE_WARN_CONES;
            spot = !cone || cos_angle >= light.direction.w ? falloff : 0.0;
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
    if (USE_AMBIENT) {
        term += m.ka.rgb * light.ambient.rgb;
    }
    if (USE_SPECULAR && n_dot_l > 0.0) {
        float shininess = m.ka.w;
        bool blinn = GENERIC ? frame.params.y == SPECULAR_BLINN : BLINN;
        float S;
        if (blinn) {
            vec3 H = normalize(L + V);
            S = specular_power(dot(N, H), shininess);
        } else {
            vec3 R = 2.0 * n_dot_l * N - L;
            S = specular_power(dot(R, V), shininess);
        }
        term += m.ks.rgb * light.specular.rgb * S;
    }
    return f_att * spot * term;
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
        // Lights are uploaded sorted by kind: points, then directional, then spots.
        for (uint i = 0u; i < POINT_LIGHTS; ++i) {
            color += light_term(lights[i], LIGHT_POINT, P, N, V, m);
        }
        for (uint i = 0u; i < DIRECTIONAL_LIGHTS; ++i) {
            color += light_term(lights[POINT_LIGHTS + i], LIGHT_DIRECTIONAL, P, N, V, m);
        }
        for (uint i = 0u; i < SPOT_LIGHTS; ++i) {
            color += light_term(lights[POINT_LIGHTS + DIRECTIONAL_LIGHTS + i], LIGHT_SPOT, P, N, V, m);
        }
        for (uint i = 0u; i < WARN_LIGHTS; ++i) {
            uint first = POINT_LIGHTS + DIRECTIONAL_LIGHTS + SPOT_LIGHTS;
            color += light_term(lights[first + i], LIGHT_WARN, P, N, V, m);
        }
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
