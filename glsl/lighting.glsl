// The classic local illumination model: the one GPU implementation. Mirrors
// src/reference/lighting.rs line by line; keep the two in step.
//
// I = ke + ka·Ia + Σ_i f_att,i · spot_i · (ka·Ia,i + kd·Id,i·max(N·L,0) + ks·Is,i·S)
// evaluated in eye space, per RGB channel, clamped to [0, 1].

// x^e with the conventions the model needs: e = 0 gives 1 (a constant term, also for x = 0),
// and x ≤ 0 gives 0 otherwise (GLSL's pow is undefined for x < 0, and for x = 0, e ≤ 0).
float specular_power(float x, float e) {
    if (e == 0.0) return 1.0;
    return x > 0.0 ? pow(x, e) : 0.0;
}

// P: eye-space point, N: unit normal, V: unit vector from P to the eye.
vec3 illuminate(vec3 P, vec3 N, vec3 V, Material m) {
    vec3 color = m.ke.rgb + m.ka.rgb * frame.global_ambient.rgb;
    float shininess = m.ka.w;
    uint count = frame.params.x;
    for (uint i = 0u; i < count; ++i) {
        Light light = lights[i];
        uint kind = uint(light.position.w);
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
            vec3 k = light.attenuation.xyz;
            f_att = 1.0 / (k.x + k.y * d + k.z * d * d);
            if (kind == LIGHT_SPOT) {
                float cos_angle = dot(-L, light.direction.xyz);
                spot = cos_angle >= light.direction.w ? specular_power(cos_angle, light.ambient.w) : 0.0;
            }
        }
        float n_dot_l = dot(N, L);
        float S = 0.0;
        if (n_dot_l > 0.0) {
            if (frame.params.y == SPECULAR_BLINN) {
                vec3 H = normalize(L + V);
                S = specular_power(dot(N, H), shininess);
            } else {
                vec3 R = 2.0 * n_dot_l * N - L;
                S = specular_power(dot(R, V), shininess);
            }
        }
        color += f_att * spot * (m.ka.rgb * light.ambient.rgb
                                 + m.kd.rgb * light.diffuse.rgb * max(n_dot_l, 0.0)
                                 + m.ks.rgb * light.specular.rgb * S);
    }
    return clamp(color, 0.0, 1.0);
}
