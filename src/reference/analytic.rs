//! Exact ray intersection with the procedural surfaces a mesh approximates: the unit sphere,
//! the torus and the finite plane, in object space, in f64.
//!
//! The eye-space ray is taken into object space by the inverse model-view matrix. An affine
//! map keeps the ray parameter, so a root t in object space is the eye-space distance along
//! the unit eye ray; the hit point in eye space is origin + t·dir. Normals come from the
//! exact object-space gradient, through the normal matrix. Cubes are left to their mesh,
//! which is already exact.

use glam::{DMat3, DMat4, DVec3};

use crate::eye::EyeDraw;
use crate::mesh::Shape;

/// A surface in its object space.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Surface {
    /// Unit radius, centred at the origin.
    Sphere,
    /// In the xz plane, axis y.
    Torus { major: f64, minor: f64 },
    /// The square |x|, |z| ≤ half at y = 0.
    Plane { half: f64 },
}

impl Surface {
    fn of(shape: Shape) -> Option<Surface> {
        // Sizes by magnitude, as the tessellations in mesh::shapes take them.
        match shape {
            Shape::Sphere { .. } => Some(Surface::Sphere),
            Shape::Torus {
                major_radius,
                minor_radius,
                ..
            } => Some(Surface::Torus {
                major: major_radius.abs(),
                minor: minor_radius.abs(),
            }),
            Shape::Plane { size, .. } => Some(Surface::Plane {
                half: size.abs() / 2.0,
            }),
            Shape::Cube { .. } => None,
        }
    }

    /// Where the ray `o + u·d` (unit `d`) meets the surface, ascending, negative u included
    /// (the caller filters).
    fn roots(&self, o: DVec3, d: DVec3) -> Roots {
        match *self {
            Surface::Sphere => sphere_roots(o, d),
            Surface::Torus { major, minor } => torus_roots(o, d, major, minor),
            Surface::Plane { half } => plane_roots(o, d, half),
        }
    }

    /// The outward (for the plane: +y) normal at object-space point `p`, not normalised.
    fn gradient(&self, p: DVec3) -> DVec3 {
        match *self {
            Surface::Sphere => p,
            Surface::Torus { major, minor } => torus_gradient(p, major, minor),
            Surface::Plane { .. } => DVec3::Y,
        }
    }
}

/// Up to four real roots, ascending.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Roots {
    t: [f64; 4],
    len: usize,
}

impl Roots {
    fn push(&mut self, t: f64) {
        // Callers push at most the degree of their polynomial, ≤ 4.
        self.t[self.len] = t;
        self.len += 1;
    }

    fn as_slice(&self) -> &[f64] {
        &self.t[..self.len]
    }
}

/// An exactly intersected draw: its surface and the matrices to and from object space.
#[derive(Debug, Clone, Copy)]
pub struct AnalyticDraw {
    pub draw: usize,
    surface: Surface,
    eye_to_object: DMat4,
    normal_matrix: DMat3,
}

/// Where a ray met an exact surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceHit {
    pub draw: usize,
    /// Along the unit eye ray.
    pub distance: f64,
    /// Unit, in eye space.
    pub normal: DVec3,
}

impl AnalyticDraw {
    /// The exact form of draw number `index`, where it has one (sphere, torus, plane).
    pub fn new(index: usize, draw: &EyeDraw) -> Option<Self> {
        Some(AnalyticDraw {
            draw: index,
            surface: Surface::of(draw.shape?)?,
            eye_to_object: draw.model_view.inverse(),
            normal_matrix: draw.normal_matrix,
        })
    }

    /// The nearest point at a distance > 0 along the unit eye-space ray `origin + t·dir` that
    /// `accept` allows, given its distance and unit normal (e.g. the depth range, the side).
    pub fn nearest(
        &self,
        origin: DVec3,
        dir: DVec3,
        accept: impl Fn(f64, DVec3) -> bool,
    ) -> Option<SurfaceHit> {
        let o = self.eye_to_object.transform_point3(origin);
        let d = self.eye_to_object.transform_vector3(dir);
        let scale = d.length();
        if !(scale > 0.0 && scale.is_finite()) {
            return None;
        }
        let d = d / scale;
        // u is the object-space distance; t = u / scale the eye-space one.
        let roots = self.surface.roots(o, d);
        let normal_at =
            |u: f64| (self.normal_matrix * self.surface.gradient(o + u * d)).normalize();
        let (t, normal) = roots
            .as_slice()
            .iter()
            .map(|&u| (u / scale, u))
            .filter(|&(t, _)| t > 0.0)
            .map(|(t, u)| (t, normal_at(u)))
            .find(|&(t, n)| accept(t, n))?;
        Some(SurfaceHit {
            draw: self.draw,
            distance: t,
            normal,
        })
    }
}

/// The unit sphere: |o + u·d|² = 1 with |d| = 1, i.e. u² + 2mu + c = 0, m = o·d, c = |o|² − 1.
/// The discriminant m² − c is taken as 1 − |o − m·d|² (the squared distance of the closest
/// approach), which keeps its digits for rays far away or grazing; the roots come from
/// q = −(m + sign(m)·√disc) as q and c/q, so neither root subtracts nearly equal numbers.
fn sphere_roots(o: DVec3, d: DVec3) -> Roots {
    let mut roots = Roots::default();
    let m = o.dot(d);
    let closest = o - m * d;
    let disc = 1.0 - closest.length_squared();
    if disc < 0.0 {
        return roots;
    }
    let c = o.length_squared() - 1.0;
    let q = -(m + m.signum() * disc.sqrt());
    if q == 0.0 {
        // m = 0 and disc = 0: the origin lies on the sphere and the ray is tangent there.
        roots.push(0.0);
        return roots;
    }
    let (a, b) = (q, c / q);
    roots.push(a.min(b));
    roots.push(a.max(b));
    roots
}

/// The finite square at y = 0, two-sided.
fn plane_roots(o: DVec3, d: DVec3, half: f64) -> Roots {
    let mut roots = Roots::default();
    if d.y != 0.0 {
        let u = -o.y / d.y;
        let p = o + u * d;
        if p.x.abs() <= half && p.z.abs() <= half {
            roots.push(u);
        }
    }
    roots
}

/// The torus's implicit function: negative inside the tube, zero on the surface.
/// f(p) = (|p|² + R² − r²)² − 4R²(x² + z²)
fn torus_implicit(p: DVec3, major: f64, minor: f64) -> f64 {
    let k = p.length_squared() + major * major - minor * minor;
    k * k - 4.0 * major * major * (p.x * p.x + p.z * p.z)
}

fn torus_gradient(p: DVec3, major: f64, minor: f64) -> DVec3 {
    let k = p.length_squared() + major * major - minor * minor;
    4.0 * k * p - 8.0 * major * major * DVec3::new(p.x, 0.0, p.z)
}

/// The torus by root isolation on its quartic along the ray, not by sphere tracing: sphere
/// tracing needs ever more steps as rays graze the silhouette (the step is the distance to the
/// surface), so a step cap turns into silent misses exactly where the image needs care; the
/// closed-form quartic (Ferrari) loses digits badly near double roots. Isolation is exact in
/// count and bounded in time: the real roots of a polynomial are separated by the roots of its
/// derivative, so with the derivative's roots (found the same way, down to a line) every
/// interval between them is monotone and holds at most one root, found by safeguarded Newton
/// to full f64 precision. Inside each bracket the function is the implicit evaluated at the
/// point itself, not the expanded coefficients, so the hit satisfies |f| ≈ machine precision.
///
/// The ray origin is first moved to where the ray enters the torus's bounding sphere, so the
/// coefficients stay of the size of the torus however far away the eye is. A ray through the
/// hole keeps f > 0 throughout and has no roots; a ray exactly tangent to the surface (a double
/// root with no sign change) counts as a miss, a set of rays of measure zero.
fn torus_roots(o: DVec3, d: DVec3, major: f64, minor: f64) -> Roots {
    let mut roots = Roots::default();
    // Bounding sphere of radius R + r, a hair larger so the roots lie strictly inside it.
    let radius = (major + minor) * (1.0 + 1e-6);
    let bound = sphere_roots(o / radius, d);
    let [enter, exit] = match bound.as_slice() {
        [a, b] => [a * radius, b * radius],
        _ => return roots,
    };
    if exit <= 0.0 {
        return roots;
    }
    let start = enter.max(0.0);
    let o = o + start * d;
    let len = exit - start;

    // f(o + s·d) = s⁴ + c3 s³ + c2 s² + c1 s + c0, with |d| = 1.
    let k = o.length_squared() + major * major - minor * minor;
    let m = o.dot(d);
    let rr4 = 4.0 * major * major;
    let quartic = Poly {
        c: [
            k * k - rr4 * (o.x * o.x + o.z * o.z),
            4.0 * m * k - 2.0 * rr4 * (o.x * d.x + o.z * d.z),
            4.0 * m * m + 2.0 * k - rr4 * (d.x * d.x + d.z * d.z),
            4.0 * m,
            1.0,
        ],
        degree: 4,
    };
    let f = |s: f64| torus_implicit(o + s * d, major, minor);
    let df = |s: f64| torus_gradient(o + s * d, major, minor).dot(d);
    let critical = quartic.derivative().roots(0.0, len);
    for s in monotone_roots(&f, &df, critical.as_slice(), 0.0, len).as_slice() {
        roots.push(start + s);
    }
    roots
}

/// A polynomial of degree ≤ 4, constant coefficient first, its leading coefficient nonzero.
#[derive(Debug, Clone, Copy)]
struct Poly {
    c: [f64; 5],
    degree: usize,
}

impl Poly {
    fn eval(&self, x: f64) -> f64 {
        self.c[..=self.degree]
            .iter()
            .rev()
            .fold(0.0, |acc, c| acc * x + c)
    }

    fn derivative(&self) -> Poly {
        let mut c = [0.0; 5];
        for i in 1..=self.degree {
            c[i - 1] = i as f64 * self.c[i];
        }
        Poly {
            c,
            degree: self.degree.saturating_sub(1),
        }
    }

    /// The real roots in [lo, hi], ascending, isolated between the roots of the derivative.
    fn roots(&self, lo: f64, hi: f64) -> Roots {
        match self.degree {
            0 => Roots::default(),
            1 => {
                let mut roots = Roots::default();
                let x = -self.c[0] / self.c[1];
                if (lo..=hi).contains(&x) {
                    roots.push(x);
                }
                roots
            }
            _ => {
                let dp = self.derivative();
                let critical = dp.roots(lo, hi);
                monotone_roots(
                    &|x| self.eval(x),
                    &|x| dp.eval(x),
                    critical.as_slice(),
                    lo,
                    hi,
                )
            }
        }
    }
}

/// The roots in [lo, hi] of `f`, given its critical points there (ascending): at most one in
/// each monotone piece between them, where the ends' signs differ or an end is a zero.
fn monotone_roots(
    f: &impl Fn(f64) -> f64,
    df: &impl Fn(f64) -> f64,
    critical: &[f64],
    lo: f64,
    hi: f64,
) -> Roots {
    let mut roots = Roots::default();
    let (mut a, mut fa) = (lo, f(lo));
    for &b in critical.iter().chain([hi].iter()) {
        let fb = f(b);
        if fa == 0.0 {
            roots.push(a);
        } else if fa * fb < 0.0 {
            roots.push(bracketed_root(f, df, a, b, fa));
        }
        (a, fa) = (b, fb);
    }
    if fa == 0.0 && roots.as_slice().last() != Some(&a) {
        roots.push(a);
    }
    roots
}

/// The root of `f` in [a, b], where f(a) = fa and f(b) have opposite signs: Newton steps while
/// they stay inside the shrinking bracket, bisection otherwise, until Newton's step is down to
/// rounding or the bracket cannot shrink.
fn bracketed_root(
    f: &impl Fn(f64) -> f64,
    df: &impl Fn(f64) -> f64,
    mut a: f64,
    mut b: f64,
    fa: f64,
) -> f64 {
    let negative_at_a = fa < 0.0;
    let mut x = 0.5 * (a + b);
    // Bisection alone halves the bracket each time: 200 steps exhaust any f64 interval.
    for _ in 0..200 {
        let fx = f(x);
        if fx == 0.0 {
            return x;
        }
        if (fx < 0.0) == negative_at_a {
            a = x;
        } else {
            b = x;
        }
        let mid = 0.5 * (a + b);
        if mid <= a || mid >= b {
            break;
        }
        let step = fx / df(x);
        let newton = x - step;
        if newton > a && newton < b {
            if step.abs() <= 4.0 * f64::EPSILON * x.abs() {
                return newton;
            }
            x = newton;
        } else {
            x = mid;
        }
    }
    // Whichever end of the final bracket has the smaller |f|.
    if f(a).abs() <= f(b).abs() {
        a
    } else {
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sdf(p: DVec3, major: f64, minor: f64) -> f64 {
        let q = (p.x * p.x + p.z * p.z).sqrt() - major;
        (q * q + p.y * p.y).sqrt() - minor
    }

    #[test]
    fn sphere_hit_at_known_offset() {
        // A ray along -z at height h from x = 0: meets the unit sphere at z = ±√(1 − h²).
        for h in [0.0, 0.3, 0.9, 0.999_999] {
            let o = DVec3::new(0.0, h, 10.0);
            let r = sphere_roots(o, DVec3::NEG_Z);
            let z = (1.0 - h * h).sqrt();
            assert_eq!(r.len, 2);
            assert!((r.t[0] - (10.0 - z)).abs() < 1e-12, "{h}: {:?}", r);
            assert!((r.t[1] - (10.0 + z)).abs() < 1e-12, "{h}: {:?}", r);
            let p = o + r.t[0] * DVec3::NEG_Z;
            let n = Surface::Sphere.gradient(p).normalize();
            assert!((n - DVec3::new(0.0, h, z)).length() < 1e-12);
        }
        assert_eq!(
            sphere_roots(DVec3::new(0.0, 1.01, 5.0), DVec3::NEG_Z).len,
            0
        );
        // From inside: one root behind, one ahead.
        let r = sphere_roots(DVec3::ZERO, DVec3::X);
        assert_eq!(r.as_slice(), &[-1.0, 1.0]);
    }

    #[test]
    fn sphere_is_precise_far_away() {
        // Far from the sphere the naive b² − 4ac loses everything; this form keeps ~1e-10.
        let o = DVec3::new(0.5, 0.0, 1e6);
        let r = sphere_roots(o, DVec3::NEG_Z);
        assert_eq!(r.len, 2);
        let z = 0.75f64.sqrt();
        assert!((r.t[0] - (1e6 - z)).abs() < 1e-9, "{:?}", r);
        assert!((r.t[1] - (1e6 + z)).abs() < 1e-9, "{:?}", r);
    }

    #[test]
    fn plane_is_finite_and_two_sided() {
        let d = DVec3::new(0.3, -1.0, 0.1).normalize();
        let o = DVec3::new(0.0, 2.0, 0.0);
        let r = plane_roots(o, d, 1.0);
        assert_eq!(r.len, 1);
        assert!((o + r.t[0] * d).y.abs() < 1e-15);
        assert_eq!(plane_roots(-o, -d, 1.0).len, 1, "from below");
        assert_eq!(plane_roots(o, d, 0.5).len, 0, "past the edge");
        assert_eq!(plane_roots(o, DVec3::X, 1.0).len, 0, "parallel");
    }

    #[test]
    fn poly_roots_of_known_quartic() {
        // (x − 1)(x − 2)(x − 3)(x − 4) = x⁴ − 10x³ + 35x² − 50x + 24
        let p = Poly {
            c: [24.0, -50.0, 35.0, -10.0, 1.0],
            degree: 4,
        };
        let r = p.roots(0.0, 10.0);
        assert_eq!(r.len, 4);
        for (got, want) in r.as_slice().iter().zip([1.0, 2.0, 3.0, 4.0]) {
            assert!((got - want).abs() < 1e-14, "{r:?}");
        }
        assert_eq!(p.roots(1.5, 3.5).len, 2);
        // x² + 1 has none; x² − 2 has ±√2.
        let mut q = Poly {
            c: [1.0, 0.0, 1.0, 0.0, 0.0],
            degree: 2,
        };
        assert_eq!(q.roots(-5.0, 5.0).len, 0);
        q.c[0] = -2.0;
        let r = q.roots(-5.0, 5.0);
        assert_eq!(r.len, 2);
        assert!((r.t[1] - 2f64.sqrt()).abs() < 1e-15 && (r.t[0] + 2f64.sqrt()).abs() < 1e-15);
    }

    /// Rays from many directions and distances: every root lies on the torus to 1e-9 (both
    /// in the implicit and in true distance), every normal is unit and along the numeric
    /// gradient, and the roots agree with the torus crossings found by fine marching.
    #[test]
    fn torus_hits_lie_on_the_surface() {
        let (major, minor) = (1.0, 0.35);
        let mut seed = 0x1234_5678_9abc_def1u64;
        let mut unit = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut hits = 0;
        for _ in 0..3000 {
            let from = DVec3::new(unit() - 0.5, unit() - 0.5, unit() - 0.5).normalize()
                * (2.0 + 30.0 * unit());
            let aim = DVec3::new(unit() - 0.5, 0.5 * (unit() - 0.5), unit() - 0.5) * 3.0;
            let d = (aim - from).normalize();
            let r = torus_roots(from, d, major, minor);
            for &u in r.as_slice() {
                let p = from + u * d;
                assert!(torus_implicit(p, major, minor).abs() < 1e-9, "{p}");
                assert!(sdf(p, major, minor).abs() < 1e-9, "{p}");
                let n = torus_gradient(p, major, minor).normalize();
                assert!((n.length() - 1.0).abs() < 1e-12);
                let h = 1e-6;
                let numeric = DVec3::new(
                    sdf(p + DVec3::X * h, major, minor) - sdf(p - DVec3::X * h, major, minor),
                    sdf(p + DVec3::Y * h, major, minor) - sdf(p - DVec3::Y * h, major, minor),
                    sdf(p + DVec3::Z * h, major, minor) - sdf(p - DVec3::Z * h, major, minor),
                )
                .normalize();
                assert!((n - numeric).length() < 1e-6, "{n} vs {numeric}");
            }
            assert!(r.as_slice().windows(2).all(|w| w[0] < w[1]));
            // Count the sign changes of the true distance by marching in small steps.
            let far = from.length() + 2.0;
            let steps = 20_000;
            let mut crossings = 0;
            let mut prev = sdf(from, major, minor);
            for i in 1..=steps {
                let cur = sdf(from + d * (far * i as f64 / steps as f64), major, minor);
                crossings += usize::from((prev < 0.0) != (cur < 0.0));
                prev = cur;
            }
            assert_eq!(r.len, crossings, "from {from} along {d}: {r:?}");
            hits += usize::from(r.len > 0);
        }
        assert!(hits > 500, "{hits}");
    }

    #[test]
    fn torus_hole_and_grazing() {
        let (major, minor) = (1.0, 0.25);
        // Straight down the axis, and slanted through the hole: no roots.
        assert_eq!(
            torus_roots(DVec3::new(0.0, 5.0, 0.0), DVec3::NEG_Y, major, minor).len,
            0
        );
        let d = DVec3::new(0.1, -1.0, 0.05).normalize();
        assert_eq!(
            torus_roots(DVec3::new(-0.2, 4.0, 0.0), d, major, minor).len,
            0
        );
        // Along the x axis: four crossings at ±0.75 and ±1.25.
        let r = torus_roots(DVec3::new(-5.0, 0.0, 0.0), DVec3::X, major, minor);
        let want = [3.75, 4.25, 5.75, 6.25];
        assert_eq!(r.len, 4, "{r:?}");
        for (got, want) in r.as_slice().iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{r:?}");
        }
        // Just above and just below the top of the tube (y = r), along x.
        let over = torus_roots(DVec3::new(-5.0, minor + 1e-9, 0.0), DVec3::X, major, minor);
        assert_eq!(over.len, 0);
        let under = torus_roots(DVec3::new(-5.0, minor - 1e-9, 0.0), DVec3::X, major, minor);
        assert_eq!(under.len, 4, "{under:?}");
        for &u in under.as_slice() {
            let p = DVec3::new(-5.0 + u, minor - 1e-9, 0.0);
            assert!(torus_implicit(p, major, minor).abs() < 1e-9);
        }
        // Past the outer rim, tangent-near.
        let rim = torus_roots(
            DVec3::new(1.25 + 1e-9, 0.0, 5.0),
            DVec3::NEG_Z,
            major,
            minor,
        );
        assert_eq!(rim.len, 0);
    }

    #[test]
    fn transforms_between_eye_and_object_space() {
        use crate::mesh::sphere;
        // A sphere scaled by 2 and moved to z = -10 in eye space.
        let mesh = sphere(8, 4);
        let model_view = DMat4::from_translation(DVec3::new(0.0, 0.0, -10.0))
            * DMat4::from_scale(DVec3::splat(2.0));
        let draw = EyeDraw {
            mesh: &mesh,
            shape: Some(Shape::Sphere {
                segments: 8,
                rings: 4,
            }),
            material: Default::default(),
            model_view,
            normal_matrix: crate::eye::normal_matrix(&model_view),
        };
        let a = AnalyticDraw::new(5, &draw).expect("a sphere is analytic");
        let dir = DVec3::new(0.0, 1.0, -10.0).normalize();
        let hit = a.nearest(DVec3::ZERO, dir, |_, _| true).expect("hits");
        let p = dir * hit.distance;
        assert_eq!(hit.draw, 5);
        assert!(((p - DVec3::new(0.0, 0.0, -10.0)).length() - 2.0).abs() < 1e-12);
        let n = (p - DVec3::new(0.0, 0.0, -10.0)) / 2.0;
        assert!((hit.normal - n).length() < 1e-12);
        // The depth filter moves on to the far side.
        let back = a
            .nearest(DVec3::ZERO, dir, |t, _| t > hit.distance + 1e-6)
            .expect("far side");
        assert!(back.distance > hit.distance && back.normal.z < 0.0);
        let cube = EyeDraw {
            shape: Some(Shape::Cube { size: 1.0 }),
            ..draw
        };
        assert!(AnalyticDraw::new(0, &cube).is_none());
    }
}
