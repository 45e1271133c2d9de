// The adaptive mode's criterion: an upper bound on |Gouraud − Phong| anywhere inside one
// triangle. Mirrors src/reference/criterion.rs line by line (its comments and ADAPTIVE.md give
// the derivation); keep the two in step. Needs scene.glsl and lighting.glsl first.
//
// A Jet bounds a term's value (v) and its first (d1) and second (d2) derivatives along any
// segment from a point of the triangle to a corner; the error of interpolating it linearly is
// at most min(d2/2, d1, v). Rates are vec2: x their reach (over the triangle's diameter, for
// the ranges quantities take), y their spread (over the radius of the smallest ball around the
// corners, for the error bounds).

// An unbounded derivative (a kink or step inside): large, finite when squared in f32.
const float BIG = 1e18;
const float MIN_NORMAL_COS = 0.1;
const float MIN_HALF_LENGTH = 0.1;
const float UNBOUNDED = 3.0e38;  // the bound of a triangle the criterion does not cover

struct Jet {
    float v;
    float d1;
    float d2;
};

Jet jet_constant(float v) { return Jet(v, 0.0, 0.0); }
Jet jet_step(float v) { return Jet(v, BIG, BIG); }

Jet jet_mul(Jet a, Jet b) {
    return Jet(a.v * b.v, min(a.d1 * b.v + a.v * b.d1, BIG),
               min(a.d2 * b.v + 2.0 * a.d1 * b.d1 + a.v * b.d2, BIG));
}

Jet jet_add(Jet a, Jet b) { return Jet(a.v + b.v, min(a.d1 + b.d1, BIG), min(a.d2 + b.d2, BIG)); }

Jet jet_scale(Jet a, float k) { return Jet(a.v * k, min(a.d1 * k, BIG), min(a.d2 * k, BIG)); }

float jet_error(Jet a) { return min(min(0.5 * a.d2, a.d1), a.v); }

// φ(x) = max(x, 0)^e for x in [lo, hi] with derivative bounds x1, x2 (the chain rule).
Jet power_jet(float lo, float hi, float x1, float x2, float e) {
    if (e == 0.0) return jet_constant(1.0);
    if (hi <= 0.0) return jet_constant(0.0);
    float p1;
    float p2;
    if (e >= 2.0) {
        // One pow: hi^(e−2), then hi^(e−1) and hi^e from it.
        float h = pow(hi, e - 2.0);
        p2 = e * (e - 1.0) * h;
        p1 = e * h * hi;
        return Jet(h * hi * hi, min(p1 * x1, BIG), min(p2 * x1 * x1 + p1 * x2, BIG));
    } else if (e >= 1.0) {
        p1 = e * pow(hi, e - 1.0);
        p2 = lo > 0.0 ? e * (e - 1.0) * pow(lo, e - 2.0) : BIG;
    } else if (lo > 0.0) {
        p1 = e * pow(lo, e - 1.0);
        p2 = e * (1.0 - e) * pow(lo, e - 2.0);
    } else {
        p1 = BIG;
        p2 = BIG;
    }
    return Jet(pow(hi, e), min(p1 * x1, BIG), min(p2 * x1 * x1 + p1 * x2, BIG));
}

// The range (x, y) a cosine of two unit vectors takes inside the triangle: every point is within
// d1 (the vectors' turn) times the angle's sine of each corner's value, and within d2/2 of the
// corners' interpolation; z: the largest sine over the range, which callers scale their
// first-derivative rates by ((A·B)' = A'·B⊥ + A·B'⊥).
vec2 range_within(vec3 c, float d1, float d2) {
    float hi = max(max(c.x, c.y), c.z);
    float lo = min(min(c.x, c.y), c.z);
    return vec2(max(max(hi - d1, lo - 0.5 * d2), -1.0), min(min(lo + d1, hi + 0.5 * d2), 1.0));
}

float largest_sine(vec2 range) {
    if (range.x <= 0.0 && range.y >= 0.0) return 1.0;
    float nearest = min(abs(range.x), abs(range.y));
    return sqrt(max(1.0 - nearest * nearest, 0.0));
}

vec3 cosine_range(vec3 c, float d1, float d2) {
    float sine = largest_sine(range_within(c, d1, d2));
    return vec3(range_within(c, d1 * sine, d2), sine);
}

// max(c, 0) for a cosine with corner values c: a kink where its range crosses zero.
Jet clipped_cosine(vec3 c, vec2 c1, float c2) {
    vec3 range = cosine_range(c, c1.x, c2);
    if (range.y <= 0.0) return jet_constant(0.0);
    return Jet(range.y, min(c1.y * range.z, BIG), range.x >= 0.0 ? min(c2, BIG) : BIG);
}

float largest(vec3 v) { return max(max(max(v.x, v.y), v.z), 0.0); }

// The triangle's unit normal (zero for a degenerate one), for distances to its plane.
vec3 unit_face(vec3 p[3]) {
    vec3 f = cross(p[1] - p[0], p[2] - p[0]);
    float len = length(f);
    return len > 0.0 ? f / len : vec3(0.0);
}

// The radius of the smallest ball around three points: half the longest side where the
// triangle is right or obtuse, its circumradius otherwise.
float enclosing_radius(vec3 p[3]) {
    vec3 e = vec3(dot(p[1] - p[2], p[1] - p[2]), dot(p[2] - p[0], p[2] - p[0]),
                  dot(p[0] - p[1], p[0] - p[1]));
    float longest = max(max(e.x, e.y), e.z);
    float area2 = length(cross(p[1] - p[0], p[2] - p[0]));
    if (2.0 * longest >= e.x + e.y + e.z || area2 == 0.0) return 0.5 * sqrt(longest);
    return max(sqrt(e.x * e.y * e.z) / (2.0 * area2), 0.5 * sqrt(longest));
}

// The rates (size / near) at which a unit vector toward q turns across the triangle, near a
// lower bound on the distance from q to it, from the corners' distances d to q, the triangle's
// corner p0 and unit normal face; size: its diameter and spread radius. x negative where q may
// touch the triangle.
vec2 turn_rate(vec3 d, vec3 p0, vec3 face, vec2 size, vec3 q, out float near) {
    float far = max(max(d.x, d.y), d.z);
    near = max(far - size.x, abs(dot(face, q - p0)));
    return near > 1e-9 * max(far, 1e-30) ? size / near : vec2(-1.0);
}

Jet attenuation_jet(Light light, vec3 d, float near, vec2 size) {
    float diam = size.x;
    float spread = size.y;
    vec4 k = light.attenuation;
    float cap = k.w;
    float far = min(min(d.x, d.y), d.z) + diam;
    float q_near = max(k.x + k.y * near + k.z * near * near, ATTENUATION_MIN_DENOMINATOR);
    float q_far = max(k.x + k.y * far + k.z * far * far, ATTENUATION_MIN_DENOMINATOR);
    if (1.0 / q_far >= cap) return jet_constant(cap);
    float q1 = k.y + 2.0 * k.z * far;
    float f1 = q1 / (q_near * q_near);
    float f2 = 2.0 * q1 * q1 / (q_near * q_near * q_near) + 2.0 * k.z / (q_near * q_near);
    float d2 = 1.0 / q_near > cap ? BIG : min(f2 * spread * spread + f1 * spread * spread / near, BIG);
    return Jet(min(1.0 / q_near, cap), min(f1 * spread, BIG), d2);
}

Jet spot_edge_jet(vec2 range, float x1, float x2, float cos_outer, float cos_inner) {
    if (USE_SOFT_SPOT && cos_inner > cos_outer) {
        float w = cos_inner - cos_outer;
        if (range.y <= cos_outer) return jet_constant(0.0);
        if (range.x >= cos_inner) return jet_constant(1.0);
        float t = clamp((range.y - cos_outer) / w, 0.0, 1.0);
        return Jet(t * t * (3.0 - 2.0 * t), min(1.5 / w * x1, BIG),
                   min(6.0 / (w * w) * x1 * x1 + 1.5 / w * x2, BIG));
    }
    if (range.x >= cos_outer) return jet_constant(1.0);
    if (range.y < cos_outer) return jet_constant(0.0);
    return jet_step(1.0);
}

// max(x, 0)^e, with x^0 = 1 (power_near_one's conventions).
float power(float x, float e) {
    return e == 0.0 ? 1.0 : pow(max(x, 0.0), e);
}

// One light's term as a jet (false where the light may touch the triangle); `constant` gets
// the part that does not vary (the unattenuated ambient part), `corner` the largest the whole
// term can be at a corner (each factor at its largest corner value). size: the triangle's
// diameter and spread radius; wn, n2: the normal's rates and second-derivative bound; wv: the
// view's rates.
bool light_jet(Light light, uint kind, vec3 p[3], vec3 face, vec3 n[3], Material m, vec2 size,
               vec2 wn, float n2, vec2 wv, vec3 view[3], out Jet term, out float constant,
               out float corner) {
    Jet f_att = jet_constant(1.0);
    Jet spot = jet_constant(1.0);
    // Attenuation and the spot factor decrease with distance and with the angle off the axis.
    float f_att_corner = 1.0;
    float spot_corner = 1.0;
    vec3 l[3];
    vec2 wl = vec2(0.0);
    if (kind == LIGHT_DIRECTIONAL) {
        l[0] = -light.direction.xyz;
        l[1] = l[0];
        l[2] = l[0];
    } else {
        vec3 q = light.position.xyz;
        for (uint k = 0u; k < 3u; ++k) l[k] = q - p[k];
        vec3 d = vec3(length(l[0]), length(l[1]), length(l[2]));
        float near;
        wl = turn_rate(d, p[0], face, size, q, near);
        if (wl.x < 0.0) return false;
        for (uint k = 0u; k < 3u; ++k) l[k] /= d[k];
        if (USE_ATTENUATION) {
            f_att = attenuation_jet(light, d, near, size);
            vec4 k = light.attenuation;
            float nearest = min(min(d.x, d.y), d.z);
            float q_corner = k.x + k.y * nearest + k.z * nearest * nearest;
            f_att_corner = min(1.0 / max(q_corner, ATTENUATION_MIN_DENOMINATOR), k.w);
        }
        if (kind == LIGHT_SPOT || kind == LIGHT_WARN) {
            vec3 axis = light.direction.xyz;
            vec3 x = vec3(dot(-l[0], axis), dot(-l[1], axis), dot(-l[2], axis));
            vec3 range = cosine_range(x, wl.x, 3.0 * wl.y * wl.y);
            float x1 = wl.y * range.z;
            Jet falloff = USE_SPOT_FALLOFF
                ? power_jet(range.x, range.y, x1, 3.0 * wl.y * wl.y, light.ambient.w)
                : jet_constant(1.0);
            float top = max(max(x.x, x.y), x.z);
            float falloff_corner = USE_SPOT_FALLOFF ? power(top, light.ambient.w) : 1.0;
            if (kind == LIGHT_SPOT) {
                spot = jet_mul(falloff, spot_edge_jet(range.xy, x1, 3.0 * wl.y * wl.y, light.direction.w, light.diffuse.w));
                spot_corner = falloff_corner * spot_edge(top, light.direction.w, light.diffuse.w);
            } else {
                float c = light.direction.w;
                spot = USE_WARN_CONES ? jet_mul(falloff, spot_edge_jet(range.xy, x1, 3.0 * wl.y * wl.y, c, c)) : falloff;
                spot_corner = USE_WARN_CONES && top < c ? 0.0 : falloff_corner;
            }
        }
        if (kind == LIGHT_WARN && USE_WARN_FLAPS) {
            // The flaps' box is convex: a triangle inside at its corners is inside.
            bool inside = true;
            bool any_inside = false;
            bvec3 below = bvec3(true);
            bvec3 above = bvec3(true);
            for (uint k = 0u; k < 3u; ++k) {
                vec3 w = mat3(frame.eye_to_world) * p[k];
                bool in_box = all(greaterThanEqual(w, light.flap_lo.xyz))
                    && all(lessThanEqual(w, light.flap_hi.xyz));
                inside = inside && in_box;
                any_inside = any_inside || in_box;
                below = bvec3(ivec3(below) & ivec3(lessThan(w, light.flap_lo.xyz)));
                above = bvec3(ivec3(above) & ivec3(greaterThan(w, light.flap_hi.xyz)));
            }
            Jet box = inside ? jet_constant(1.0)
                : (any(below) || any(above)) ? jet_constant(0.0) : jet_step(1.0);
            spot = jet_mul(spot, box);
            if (!any_inside) spot_corner = 0.0;
        }
    }
    vec3 nl = vec3(dot(n[0], l[0]), dot(n[1], l[1]), dot(n[2], l[2]));
    vec2 nl1 = wn + wl;
    float nl2 = n2 + 2.0 * wn.y * wl.y + 3.0 * wl.y * wl.y;
    Jet diffuse = clipped_cosine(nl, nl1, nl2);
    float ks = largest(m.ks.rgb * light.specular.rgb);
    Jet specular = jet_constant(0.0);
    float specular_corner = 0.0;
    float nl_top = max(max(nl.x, nl.y), nl.z);
    vec2 nl_range = cosine_range(nl, nl1.x, nl2).xy;
    if (USE_SPECULAR && ks > 0.0 && nl_range.y > 0.0) {
        bool blinn = GENERIC ? frame.params.y == SPECULAR_BLINN : BLINN;
        vec3 c;
        vec2 c1;
        float c2;
        bool bounded = true;
        if (blinn) {
            vec3 w0 = l[0] + view[0];
            vec3 w1 = l[1] + view[1];
            vec3 w2 = l[2] + view[2];
            float shortest = min(min(length(w0), length(w1)), length(w2)) - (wl.x + wv.x);
            bounded = shortest >= MIN_HALF_LENGTH;
            shortest = max(shortest, MIN_HALF_LENGTH);
            vec2 wh = (wl + wv) / shortest;
            float h2 = 3.0 * (wl.y * wl.y + wv.y * wv.y) / shortest + 3.0 * wh.y * wh.y;
            c = vec3(dot(n[0], normalize(w0)), dot(n[1], normalize(w1)), dot(n[2], normalize(w2)));
            c1 = wn + wh;
            c2 = n2 + 2.0 * wn.y * wh.y + h2;
        } else {
            vec2 r1 = 2.0 * wn + wl;
            float r2 = 4.0 * n2 + 4.0 * wn.y * wn.y + 8.0 * wn.y * wl.y + 9.0 * wl.y * wl.y;
            for (uint k = 0u; k < 3u; ++k) c[k] = dot(2.0 * nl[k] * n[k] - l[k], view[k]);
            c1 = r1 + wv;
            c2 = r2 + 2.0 * r1.y * wv.y + 3.0 * wv.y * wv.y;
        }
        if (bounded) {
            vec3 range = cosine_range(c, c1.x, c2);
            specular = power_jet(range.x, range.y, c1.y * range.z, c2, m.ka.w);
            specular_corner = power(max(max(c.x, c.y), c.z), m.ka.w);
        } else {
            specular = jet_step(1.0);
            specular_corner = 1.0;
        }
        if (nl_top <= 0.0) specular_corner = 0.0;  // off at every corner
        // The highlight is switched off where N·L ≤ 0: a step, where that may happen inside.
        if (nl_range.x <= 0.0) specular = jet_step(specular.v);
    }
    float ambient = USE_AMBIENT ? largest(m.ka.rgb * light.ambient.rgb) : 0.0;
    float kd = largest(m.kd.rgb * light.diffuse.rgb);
    Jet lit = jet_add(jet_scale(diffuse, kd), jet_scale(specular, ks));
    float lit_corner = kd * max(nl_top, 0.0) + ks * specular_corner;
    Jet reach = jet_mul(f_att, spot);
    float reach_corner = f_att_corner * spot_corner;
    if (LIGHT_AMBIENT_IS_CONSTANT) {
        term = jet_mul(reach, lit);
        constant = ambient;
        corner = ambient + reach_corner * lit_corner;
    } else {
        term = jet_mul(reach, jet_add(lit, jet_constant(ambient)));
        constant = 0.0;
        corner = reach_corner * (ambient + lit_corner);
    }
    return true;
}

// Adds one light's bound to `error` and its largest values, anywhere and at a corner, to
// `brightest`; false where the triangle is outside what the bound covers.
bool add_light(Light light, uint kind, vec3 p[3], vec3 face, vec3 n[3], Material m, vec2 size,
               vec2 wn, float n2, vec2 wv, vec3 view[3], inout float error,
               inout vec2 brightest) {
    Jet term;
    float constant;
    float corner;
    if (!light_jet(light, kind, p, face, n, m, size, wn, n2, wv, view, term, constant, corner)) {
        return false;
    }
    error += jet_error(term);
    brightest += vec2(term.v + constant, corner);
    return true;
}

// The `count` lights of one kind from lights[first], each added while every light so far is
// covered and the bound is within `stop`; LIGHT_LOOP (lighting.glsl) unrolls the loop or not.
void add_light_bounds(uint kind, uint first, uint count, vec3 p[3], vec3 face, vec3 n[3],
                      Material m, vec2 size, vec2 wn, float n2, vec2 wv, vec3 view[3],
                      float stop, inout bool covered, inout float error, inout vec2 brightest) {
    LIGHT_LOOP for (uint i = 0u; i < count; ++i) {
        if (covered && error <= stop) {
            covered = add_light(lights[first + i], kind, p, face, n, m, size, wn, n2, wv, view,
                                error, brightest);
        }
    }
}

// The bound, in [0, 1] color units, on |Gouraud − Phong| over the triangle with eye-space
// corners p and unit normals n (reversed for a back face under two-sided lighting). Once it
// passes the tolerance, the lights not yet added are left out: the value is then only known to
// be above the tolerance (src/reference/criterion.rs computes it whole).
float gouraud_error_bound(vec3 p[3], vec3 n[3], Material m) {
    float diam = max(max(length(p[1] - p[0]), length(p[2] - p[1])), length(p[0] - p[2]));
    vec2 size = vec2(diam, enclosing_radius(p));
    vec3 face = unit_face(p);
    float min_cos = min(min(dot(n[0], n[1]), dot(n[1], n[2])), dot(n[2], n[0]));
    if (min_cos < MIN_NORMAL_COS) return UNBOUNDED;
    float chord = max(max(length(n[0] - n[1]), length(n[1] - n[2])), length(n[2] - n[0]));
    // |Σ b N| ≥ √(min N_j·N_k): the interpolated normal's shortest length.
    vec2 wn = vec2(chord, enclosing_radius(n)) / sqrt(min_cos);
    // |N̂''| ≤ |N̂'|² + 2|r'/r||N̂'| with r = |N|, |r'| ≤ 1 − min N_j·N_k (ADAPTIVE.md).
    float n2 = wn.y * wn.y + 2.0 * (1.0 - min_cos) / sqrt(min_cos) * wn.y;
    vec2 wv = vec2(0.0);
    vec3 view[3];
    for (uint k = 0u; k < 3u; ++k) view[k] = view_vector(p[k]);
    if (!IS_INFINITE_VIEWER) {
        float near;
        vec3 d = vec3(length(p[0]), length(p[1]), length(p[2]));
        wv = turn_rate(d, p[0], face, size, vec3(0.0), near);
        if (wv.x < 0.0) return UNBOUNDED;
    }
    float error = 0.0;
    // The largest the color can be anywhere on the triangle (x) and at its corners (y).
    vec2 brightest = vec2((USE_EMISSION ? largest(m.ke.rgb) : 0.0)
        + (USE_AMBIENT ? largest(m.ka.rgb * frame.global_ambient.rgb) : 0.0));
    // Past the tolerance the triangle is promoted whatever the other lights add: stop there
    // (not with depth cueing, whose scale s ≤ 1 may bring the sum back under it).
    float stop = USE_DEPTH_CUE ? UNBOUNDED : frame.adaptive.x;
    bool covered = true;
    if (GENERIC) {
#ifdef GENERIC_LIGHT_LOOP
        for (uint i = 0u; i < frame.params.x; ++i) {
            if (covered && error <= stop) {
                covered = add_light(lights[i], uint(lights[i].position.w), p, face, n, m, size,
                                    wn, n2, wv, view, error, brightest);
            }
        }
#else
        // The runtime light loop is in the -generic variant only (build.rs): GPU-assisted
        // validation instruments this whole module, and lavapipe refuses the CFG it makes of
        // that loop ("Invalid back or cross-edge"), so the specialised pipelines go without.
        return UNBOUNDED;
#endif
    } else {
        add_light_bounds(LIGHT_POINT, 0u, POINT_LIGHTS, p, face, n, m, size, wn, n2, wv, view,
                         stop, covered, error, brightest);
        add_light_bounds(LIGHT_DIRECTIONAL, POINT_LIGHTS, DIRECTIONAL_LIGHTS, p, face, n, m,
                         size, wn, n2, wv, view, stop, covered, error, brightest);
        add_light_bounds(LIGHT_SPOT, POINT_LIGHTS + DIRECTIONAL_LIGHTS, SPOT_LIGHTS, p, face, n,
                         m, size, wn, n2, wv, view, stop, covered, error, brightest);
        add_light_bounds(LIGHT_WARN, POINT_LIGHTS + DIRECTIONAL_LIGHTS + SPOT_LIGHTS,
                         WARN_LIGHTS, p, face, n, m, size, wn, n2, wv, view, stop, covered,
                         error, brightest);
    }
    if (!covered) return UNBOUNDED;
    bool scales = GENERIC ? frame.params.w == OVERFLOW_SCALE : OVERFLOW_SCALES;
    if (scales) {
        if (brightest.x > 1.0) return UNBOUNDED;
    } else if (brightest.y > 1.0) {
        // Clamping is 1-Lipschitz; interpolating clamped corners adds at most their excess.
        error += brightest.y - 1.0;
    }
    if (USE_DEPTH_CUE) {
        vec4 cue = frame.depth_cue;
        vec3 depth = -vec3(p[0].z, p[1].z, p[2].z);
        vec3 t = clamp((depth - cue.x) / (cue.y - cue.x), 0.0, 1.0);
        vec3 s = cue.z + t * (cue.w - cue.z);
        float s_min = min(min(s.x, s.y), s.z);
        float s_max = max(max(s.x, s.y), s.z);
        float spread = s_max - s_min;
        float nearest = min(min(depth.x, depth.y), depth.z);
        float farthest = max(max(depth.x, depth.y), depth.z);
        bool crosses = (nearest < cue.x && farthest > cue.x) || (nearest < cue.y && farthest > cue.y);
        error = s_max * error + spread / 4.0;
        if (crosses) error += spread * (1.0 + largest(frame.depth_cue_color.rgb));
    }
    return error;
}
