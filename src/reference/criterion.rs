//! The adaptive mode's criterion in f64: an upper bound on how far Gouraud's color can be from
//! Phong's anywhere inside one triangle, from the lighting across it. A triangle whose bound is
//! within the tolerance is shaded per vertex, any other per fragment. Mirrors
//! glsl/criterion.glsl line by line; keep the two in step. ADAPTIVE.md has the derivation.
//!
//! In short: along the segment from any point x of the triangle to a corner, a light's term g
//! satisfies Σ b_k g(x_k) − g(x) = Σ b_k ½ g''(ξ_k) (the first-order terms cancel, as
//! Σ b_k (x_k − x) = 0), so |Gouraud − Phong| ≤ ½ sup|g''|; also ≤ sup|g'| and ≤ sup g. A
//! [`Jet`] carries those three bounds through the model's factors (product and chain rules),
//! from the rates at which the unit normal, light and view vectors can turn across the
//! triangle.
//!
//! Every rate comes twice (a [`DVec2`]): `x`, its *reach*, over the longest segment in the
//! triangle (its diameter; the ranges a quantity can take come from it), and `y`, its *spread*,
//! from the radius of the smallest ball around the corners, which bounds Σ b_k |x_k − x|² (the
//! weighted spread of the corners about any point of the triangle): the error bounds come
//! from it, as they are weighted sums over the corners.

use glam::{DVec2, DVec3};

use super::lighting::Lighting;
use crate::scene::{cone_cos, spot_edge, Light, LightKind, Material};
use crate::shading::{AttenuationForm, LightAmbient, Overflow, SpecularModel, Viewer};

/// Stands for an unbounded derivative (a kink or a step may lie inside): large, yet finite in
/// f32 when squared, so that 0 · BIG is 0 rather than NaN.
pub const BIG: f64 = 1e18;
/// Normals further apart than this (cosine) are not bounded: the interpolated normal may
/// nearly cancel. Such triangles are always promoted.
pub const MIN_NORMAL_COS: f64 = 0.1;
/// |L + V| below this leaves H too unsteady to bound (the light nearly behind the point).
pub const MIN_HALF_LENGTH: f64 = 0.1;

/// Bounds over one triangle on a term's value, and on its first and second derivatives along
/// any segment from a point of the triangle to one of its corners (parameter 0 to 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet {
    pub v: f64,
    pub d1: f64,
    pub d2: f64,
}

fn capped(x: f64) -> f64 {
    x.min(BIG)
}

impl Jet {
    pub const ZERO: Jet = Jet::constant(0.0);
    pub const ONE: Jet = Jet::constant(1.0);

    pub const fn constant(v: f64) -> Jet {
        Jet {
            v,
            d1: 0.0,
            d2: 0.0,
        }
    }

    /// A factor that may step inside the triangle: only its size is known.
    pub const fn step(v: f64) -> Jet {
        Jet {
            v,
            d1: BIG,
            d2: BIG,
        }
    }

    pub fn times(self, o: Jet) -> Jet {
        Jet {
            v: self.v * o.v,
            d1: capped(self.d1 * o.v + self.v * o.d1),
            d2: capped(self.d2 * o.v + 2.0 * self.d1 * o.d1 + self.v * o.d2),
        }
    }

    pub fn plus(self, o: Jet) -> Jet {
        Jet {
            v: self.v + o.v,
            d1: capped(self.d1 + o.d1),
            d2: capped(self.d2 + o.d2),
        }
    }

    pub fn scale(self, k: f64) -> Jet {
        Jet {
            v: self.v * k,
            d1: capped(self.d1 * k),
            d2: capped(self.d2 * k),
        }
    }

    /// The most linear interpolation of a term in [0, v] can differ from the term itself.
    pub fn error(self) -> f64 {
        (0.5 * self.d2).min(self.d1).min(self.v)
    }
}

/// φ(x) = max(x, 0)^e of a quantity x in [lo, hi] whose first and second derivatives are
/// bounded by x1 and x2: the chain rule, with φ' and φ'' at their largest over [lo, hi].
pub fn power_jet(lo: f64, hi: f64, x1: f64, x2: f64, e: f64) -> Jet {
    if e == 0.0 {
        return Jet::ONE; // power_near_one's convention: x^0 = 1
    }
    if hi <= 0.0 {
        return Jet::ZERO;
    }
    let (p1, p2) = if e >= 2.0 {
        // φ' and φ'' grow with x.
        (e * hi.powf(e - 1.0), e * (e - 1.0) * hi.powf(e - 2.0))
    } else if e >= 1.0 {
        // φ'' grows without bound towards x = 0.
        let p2 = if lo > 0.0 {
            e * (e - 1.0) * lo.powf(e - 2.0)
        } else {
            BIG
        };
        (e * hi.powf(e - 1.0), p2)
    } else if lo > 0.0 {
        (e * lo.powf(e - 1.0), e * (1.0 - e) * lo.powf(e - 2.0))
    } else {
        (BIG, BIG)
    };
    Jet {
        v: hi.powf(e),
        d1: capped(p1 * x1),
        d2: capped(p2 * x1 * x1 + p1 * x2),
    }
}

/// The range [lo, hi] a cosine of two unit vectors takes inside the triangle, from its corner
/// values, a bound `d1` on the vectors' turn along a segment to a corner and a spread bound `d2`
/// on its second derivative (every point is within d2/2 of the corners' interpolation); and
/// `sin`, the largest sine of the angle over that range. The cosine changes at most at the
/// vectors' turn times that sine ((A·B)' = A'·B⊥ + A·B'⊥), which tightens the range; callers
/// scale their first-derivative rates by it.
fn cosine_range(corners: [f64; 3], d1: f64, d2: f64) -> (f64, f64, f64) {
    let max = corners[0].max(corners[1]).max(corners[2]);
    let min = corners[0].min(corners[1]).min(corners[2]);
    let range = |d1: f64| {
        let lo = (max - d1).max(min - 0.5 * d2).max(-1.0);
        let hi = (min + d1).min(max + 0.5 * d2).min(1.0);
        (lo, hi)
    };
    let sine = |(lo, hi): (f64, f64)| {
        if lo <= 0.0 && hi >= 0.0 {
            1.0
        } else {
            let nearest = lo.abs().min(hi.abs());
            (1.0 - nearest * nearest).max(0.0).sqrt()
        }
    };
    let sin = sine(range(d1));
    let (lo, hi) = range(d1 * sin);
    (lo, hi, sin)
}

/// A cosine with corner values `c`, first-derivative rates `c1` (reach, spread) and spread
/// second-derivative bound `c2`, clipped at zero: a jet with a kink (no second-derivative
/// bound) where the range crosses zero.
fn clipped_cosine(c: [f64; 3], c1: DVec2, c2: f64) -> Jet {
    let (lo, hi, sin) = cosine_range(c, c1.x, c2);
    let c1 = c1.y * sin;
    if hi <= 0.0 {
        Jet::ZERO
    } else if lo >= 0.0 {
        Jet {
            v: hi,
            d1: capped(c1),
            d2: capped(c2),
        }
    } else {
        Jet {
            v: hi,
            d1: capped(c1),
            d2: BIG,
        }
    }
}

fn largest(v: DVec3) -> f64 {
    v.max_element().max(0.0)
}

/// The distance from `q` to the plane of the triangle (0 for a degenerate one).
fn plane_distance(p: [DVec3; 3], q: DVec3) -> f64 {
    let f = (p[1] - p[0]).cross(p[2] - p[0]);
    let len = f.length();
    if len > 0.0 {
        (f / len).dot(q - p[0]).abs()
    } else {
        0.0
    }
}

/// The radius of the smallest ball around three points: half the longest side where the
/// triangle is right or obtuse, its circumradius otherwise.
fn enclosing_radius(p: [DVec3; 3]) -> f64 {
    let e = [
        (p[1] - p[2]).length_squared(),
        (p[2] - p[0]).length_squared(),
        (p[0] - p[1]).length_squared(),
    ];
    let longest = e[0].max(e[1]).max(e[2]);
    let area2 = (p[1] - p[0]).cross(p[2] - p[0]).length(); // twice the area
    if 2.0 * longest >= e[0] + e[1] + e[2] || area2 == 0.0 {
        0.5 * longest.sqrt()
    } else {
        // R = abc / (4 · area)
        ((e[0] * e[1] * e[2]).sqrt() / (2.0 * area2)).max(0.5 * longest.sqrt())
    }
}

/// How fast a unit vector toward or away from `q` turns across the triangle: the lower bound
/// on the distance from `q` to the triangle, and the rates (diameter, spread radius) / that
/// distance. None where `q` may touch the triangle.
fn turn_rate(p: [DVec3; 3], size: DVec2, q: DVec3) -> Option<(f64, DVec2)> {
    let far = (0..3).map(|k| (q - p[k]).length()).fold(0.0, f64::max);
    let near = (far - size.x).max(plane_distance(p, q));
    (near > 1e-9 * far.max(1e-30)).then(|| (near, size / near))
}

/// The bound, in [0, 1] color units, on |Gouraud − Phong| over the triangle with eye-space
/// corners `p` and unit normals `n` (already reversed for a back face under two-sided lighting),
/// under `lighting`. Infinite where the triangle is outside what the bound covers.
pub fn gouraud_error_bound(lighting: &Lighting, p: [DVec3; 3], n: [DVec3; 3], m: &Material) -> f64 {
    let diam = (p[1] - p[0])
        .length()
        .max((p[2] - p[1]).length())
        .max((p[0] - p[2]).length());
    let size = DVec2::new(diam, enclosing_radius(p));
    let min_cos = n[0].dot(n[1]).min(n[1].dot(n[2])).min(n[2].dot(n[0]));
    if min_cos < MIN_NORMAL_COS {
        return f64::INFINITY;
    }
    let chord = (n[0] - n[1])
        .length()
        .max((n[1] - n[2]).length())
        .max((n[2] - n[0]).length());
    // |Σ b N| ≥ √(min N_j·N_k): the interpolated normal's shortest length.
    let wn = DVec2::new(chord, enclosing_radius(n)) / min_cos.sqrt();
    // |N̂''| ≤ |N̂'|² + 2|r'/r||N̂'| with r = |N|, |r'| ≤ 1 − min N_j·N_k (ADAPTIVE.md).
    let n2 = wn.y * wn.y + 2.0 * (1.0 - min_cos) / min_cos.sqrt() * wn.y;
    let (wv, view) = match lighting.model.viewer {
        Viewer::Infinite => (DVec2::ZERO, [DVec3::Z; 3]),
        Viewer::Local => match turn_rate(p, size, DVec3::ZERO) {
            Some((_, w)) => (w, p.map(|q| (-q).normalize())),
            None => return f64::INFINITY,
        },
    };
    let mut error = 0.0;
    // The largest the color can be anywhere on the triangle, and at its corners.
    let unlit = largest(m.ke) + largest(m.ka * lighting.global_ambient);
    let (mut brightest, mut brightest_corner) = (unlit, unlit);
    for light in lighting.lights {
        let b = light_jet(lighting, light, p, n, m, size, (wn, n2), wv, view);
        let Some(b) = b else {
            return f64::INFINITY;
        };
        error += b.term.error();
        brightest += b.term.v + b.constant;
        brightest_corner += b.corner;
    }
    match lighting.model.overflow {
        // Clamping is 1-Lipschitz; interpolating clamped corners adds at most their excess.
        Overflow::Clamp if brightest_corner > 1.0 => error += brightest_corner - 1.0,
        Overflow::Scale if brightest > 1.0 => return f64::INFINITY,
        _ => {}
    }
    if let Some(cue) = lighting.depth_cue {
        let s = p.map(|q| cue.scale(-q.z));
        let (s_min, s_max) = (s[0].min(s[1]).min(s[2]), s[0].max(s[1]).max(s[2]));
        let spread = s_max - s_min;
        let depths = p.map(|q| -q.z);
        let crosses =
            |plane: f64| depths.iter().any(|&d| d < plane) && depths.iter().any(|&d| d > plane);
        // s is linear in depth, as the interpolated depth is: the product s·C interpolates with
        // at most the covariance of s and C (|C| ≤ 1); where s clamps inside, its kink costs
        // at most its spread, through C and through the cue color.
        error = s_max * error + spread / 4.0;
        if crosses(cue.front) || crosses(cue.back) {
            error += spread * (1.0 + largest(cue.color));
        }
    }
    error
}

/// One light's bound over a triangle.
struct LightBound {
    /// The term, less its constant part.
    term: Jet,
    /// The part that is constant over the triangle (the unattenuated ambient part).
    constant: f64,
    /// The largest the whole term can be at a corner: each factor at its largest corner value.
    corner: f64,
}

/// One light's term as a jet, and the part of it that is constant over the triangle (the
/// unattenuated ambient part); None where the light may touch the triangle. `size`: the
/// triangle's diameter and spread radius; `normal`: the normal's rates and its second-derivative
/// bound; `wv`: the view vector's rates.
#[allow(clippy::too_many_arguments)]
fn light_jet(
    lighting: &Lighting,
    light: &Light,
    p: [DVec3; 3],
    n: [DVec3; 3],
    m: &Material,
    size: DVec2,
    (wn, n2): (DVec2, f64),
    wv: DVec2,
    view: [DVec3; 3],
) -> Option<LightBound> {
    let mut f_att = Jet::ONE;
    let mut spot = Jet::ONE;
    // Each factor's largest value at a corner (attenuation and the spot factor decrease with
    // distance and with the angle off the axis).
    let (mut f_att_corner, mut spot_corner) = (1.0, 1.0);
    let (l, wl) = match light.kind {
        LightKind::Directional { direction } => ([-direction; 3], DVec2::ZERO),
        LightKind::Point { position }
        | LightKind::Spot { position, .. }
        | LightKind::Warn { position, .. } => {
            let (near, wl) = turn_rate(p, size, position)?;
            let d = p.map(|q| (position - q).length());
            let l = std::array::from_fn(|k| (position - p[k]) / d[k]);
            f_att = attenuation_jet(lighting, light, d, near, size);
            f_att_corner = attenuation(lighting, light, d[0].min(d[1]).min(d[2]));
            let cone = |direction: DVec3, exponent: f64, cos_outer: f64, cos_inner: f64| {
                let x = l.map(|v: DVec3| (-v).dot(direction));
                let (lo, hi, sin) = cosine_range(x, wl.x, 3.0 * wl.y * wl.y);
                let falloff = power_jet(lo, hi, wl.y * sin, 3.0 * wl.y * wl.y, exponent);
                let top = x[0].max(x[1]).max(x[2]);
                let corner = power(top, exponent) * spot_edge(top, cos_outer, cos_inner);
                let edge = spot_edge_jet(
                    lo,
                    hi,
                    (wl.y * sin, 3.0 * wl.y * wl.y),
                    cos_outer,
                    cos_inner,
                );
                (falloff.times(edge), corner)
            };
            if let LightKind::Spot {
                direction,
                cutoff_deg,
                inner_cutoff_deg,
                exponent,
                ..
            } = light.kind
            {
                (spot, spot_corner) = cone(
                    direction,
                    exponent,
                    cone_cos(cutoff_deg),
                    cone_cos(inner_cutoff_deg),
                );
            }
            if let LightKind::Warn {
                direction,
                cutoff_deg,
                exponent,
                flaps,
                ..
            } = light.kind
            {
                let c = cone_cos(cutoff_deg);
                // The flaps' box is convex: a triangle inside at its corners is inside.
                let q = p.map(|v| lighting.eye_to_world * v);
                let inside = q.iter().all(|&v| flaps.contains(v));
                let outside = (0..3).any(|a| {
                    q.iter().all(|v| v[a] < flaps.lo[a]) || q.iter().all(|v| v[a] > flaps.hi[a])
                });
                let box_jet = if inside {
                    Jet::ONE
                } else if outside {
                    Jet::ZERO
                } else {
                    Jet::step(1.0)
                };
                let (cone_jet, cone_corner) = cone(direction, exponent, c, c);
                spot = cone_jet.times(box_jet);
                let any_inside = q.iter().any(|&v| flaps.contains(v));
                spot_corner = if any_inside { cone_corner } else { 0.0 };
            }
            (l, wl)
        }
    };
    let nl = [n[0].dot(l[0]), n[1].dot(l[1]), n[2].dot(l[2])];
    let nl1 = wn + wl;
    let nl2 = n2 + 2.0 * wn.y * wl.y + 3.0 * wl.y * wl.y;
    let diffuse = clipped_cosine(nl, nl1, nl2);
    let ks = largest(m.ks * light.specular);
    let mut specular = Jet::ZERO;
    let mut specular_corner = 0.0;
    let nl_top = nl[0].max(nl[1]).max(nl[2]);
    let (nl_lo, nl_hi, _) = cosine_range(nl, nl1.x, nl2);
    if ks > 0.0 && nl_hi > 0.0 {
        let (c, c1, c2) = match lighting.model.specular {
            SpecularModel::Blinn => {
                let w = [l[0] + view[0], l[1] + view[1], l[2] + view[2]];
                let shortest = w[0].length().min(w[1].length()).min(w[2].length()) - (wl.x + wv.x);
                if shortest < MIN_HALF_LENGTH {
                    (None, DVec2::ZERO, 0.0)
                } else {
                    let wh = (wl + wv) / shortest;
                    let h2 = 3.0 * (wl.y * wl.y + wv.y * wv.y) / shortest + 3.0 * wh.y * wh.y;
                    let c = std::array::from_fn(|k| n[k].dot(w[k].normalize()));
                    (Some(c), wn + wh, n2 + 2.0 * wn.y * wh.y + h2)
                }
            }
            SpecularModel::Phong => {
                let r1 = 2.0 * wn + wl;
                let r2 = 4.0 * n2 + 4.0 * wn.y * wn.y + 8.0 * wn.y * wl.y + 9.0 * wl.y * wl.y;
                let c = std::array::from_fn(|k| (2.0 * nl[k] * n[k] - l[k]).dot(view[k]));
                (Some(c), r1 + wv, r2 + 2.0 * r1.y * wv.y + 3.0 * wv.y * wv.y)
            }
        };
        (specular, specular_corner) = match c {
            Some(c) => {
                let (lo, hi, sin) = cosine_range(c, c1.x, c2);
                let top = c[0].max(c[1]).max(c[2]);
                let jet = power_jet(lo, hi, c1.y * sin, c2, m.shininess);
                (jet, power(top, m.shininess))
            }
            None => (Jet::step(1.0), 1.0),
        };
        if nl_top <= 0.0 {
            specular_corner = 0.0; // off at every corner
        }
        // The highlight is switched off where N·L ≤ 0: a step, where that may happen inside.
        if nl_lo <= 0.0 {
            specular = Jet::step(specular.v);
        }
    }
    let ambient = largest(m.ka * light.ambient);
    let kd = largest(m.kd * light.diffuse);
    let lit = diffuse.scale(kd).plus(specular.scale(ks));
    let lit_corner = kd * nl_top.max(0.0) + ks * specular_corner;
    let reach = f_att.times(spot);
    let reach_corner = f_att_corner * spot_corner;
    Some(match lighting.model.light_ambient {
        LightAmbient::Attenuated => LightBound {
            term: reach.times(lit.plus(Jet::constant(ambient))),
            constant: 0.0,
            corner: reach_corner * (ambient + lit_corner),
        },
        LightAmbient::Constant => LightBound {
            term: reach.times(lit),
            constant: ambient,
            corner: ambient + reach_corner * lit_corner,
        },
    })
}

/// max(x, 0)^e, with x^0 = 1 (power_near_one's conventions).
fn power(x: f64, e: f64) -> f64 {
    if e == 0.0 {
        1.0
    } else {
        x.max(0.0).powf(e)
    }
}

/// f_att at distance d, as the model has it.
fn attenuation(lighting: &Lighting, light: &Light, d: f64) -> f64 {
    let k = light.attenuation;
    let f = 1.0 / (k.a + k.b * d + k.c * d * d).max(super::lighting::ATTENUATION_MIN_DENOMINATOR);
    match lighting.model.attenuation_form {
        AttenuationForm::Clamped => f.min(1.0),
        AttenuationForm::Plain => f,
    }
}

/// f_att = min(1/(a + b·d + c·d²), cap) for d in [near, min d_k + diameter]; d's rate is the
/// triangle's size, d'' ≤ spread²/near.
fn attenuation_jet(lighting: &Lighting, light: &Light, d: [f64; 3], near: f64, size: DVec2) -> Jet {
    let (diam, spread) = (size.x, size.y);
    let k = light.attenuation;
    let cap = match lighting.model.attenuation_form {
        AttenuationForm::Clamped => 1.0,
        AttenuationForm::Plain => f64::INFINITY,
    };
    let far = d[0].min(d[1]).min(d[2]) + diam;
    let q =
        |d: f64| (k.a + k.b * d + k.c * d * d).max(super::lighting::ATTENUATION_MIN_DENOMINATOR);
    let (q_near, q_far) = (q(near), q(far));
    if 1.0 / q_far >= cap {
        return Jet::constant(cap);
    }
    let q1 = k.b + 2.0 * k.c * far;
    let f1 = q1 / (q_near * q_near);
    let f2 = 2.0 * q1 * q1 / (q_near * q_near * q_near) + 2.0 * k.c / (q_near * q_near);
    let d2 = if 1.0 / q_near > cap {
        BIG // the cap's kink may lie inside
    } else {
        capped(f2 * spread * spread + f1 * spread * spread / near)
    };
    Jet {
        v: (1.0 / q_near).min(cap),
        d1: capped(f1 * spread),
        d2,
    }
}

/// A spot's edge factor (`scene::spot_edge`) over cos γ in [lo, hi], with cos γ's derivative
/// bounds `x1` and `x2`.
fn spot_edge_jet(lo: f64, hi: f64, (x1, x2): (f64, f64), cos_outer: f64, cos_inner: f64) -> Jet {
    if cos_inner > cos_outer {
        let w = cos_inner - cos_outer;
        if hi <= cos_outer {
            return Jet::ZERO;
        }
        if lo >= cos_inner {
            return Jet::ONE;
        }
        let t = ((hi - cos_outer) / w).clamp(0.0, 1.0);
        // smoothstep: |s'| ≤ 1.5/w, |s''| ≤ 6/w² in cos γ.
        return Jet {
            v: t * t * (3.0 - 2.0 * t),
            d1: capped(1.5 / w * x1),
            d2: capped(6.0 / (w * w) * x1 * x1 + 1.5 / w * x2),
        };
    }
    if lo >= cos_outer {
        Jet::ONE
    } else if hi < cos_outer {
        Jet::ZERO
    } else {
        Jet::step(1.0)
    }
}

#[cfg(test)]
mod tests;
