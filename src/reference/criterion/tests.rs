//! The criterion's tests: the bound against the error measured on a sweep of triangles, its
//! tightness on smooth ones, a highlight peaked inside a triangle and a flat-lit triangle.

use super::*;
use crate::reference::lighting::unit_or;
use crate::scene::{Attenuation, Flaps};
use crate::shading::ModelChoices;

/// Gouraud's and Phong's colors at barycentrics `b`, as the reference evaluates them.
fn both(l: &Lighting, p: [DVec3; 3], n: [DVec3; 3], m: &Material, b: [f64; 3]) -> (DVec3, DVec3) {
    let gouraud: DVec3 = (0..3)
        .map(|k| l.illuminate(p[k], n[k], l.view(p[k]), m) * b[k])
        .sum();
    let x = p[0] * b[0] + p[1] * b[1] + p[2] * b[2];
    let v = l.view(x);
    let normal = unit_or(n[0] * b[0] + n[1] * b[1] + n[2] * b[2], v);
    (gouraud, l.illuminate(x, normal, v, m))
}

/// The largest |Gouraud − Phong| over a fine grid of the triangle's barycentrics.
fn measured(l: &Lighting, p: [DVec3; 3], n: [DVec3; 3], m: &Material) -> f64 {
    let steps = 24;
    let mut worst: f64 = 0.0;
    for i in 0..=steps {
        for j in 0..=steps - i {
            let b = [i as f64 / steps as f64, j as f64 / steps as f64, 0.0];
            let b = [b[0], b[1], 1.0 - b[0] - b[1]];
            let (g, ph) = both(l, p, n, m, b);
            worst = worst.max((g - ph).abs().max_element());
        }
    }
    worst
}

/// A small deterministic generator, so the sweep is the same on every run.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn unit(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(self.next(), self.next(), self.next()) * 2.0 - 1.0;
            if v.length_squared() > 0.01 && v.length_squared() < 1.0 {
                return v.normalize();
            }
        }
    }
}

fn light(kind: LightKind, attenuation: Attenuation) -> Light {
    Light {
        kind,
        ambient: DVec3::splat(0.1),
        diffuse: DVec3::new(0.9, 0.7, 0.5),
        specular: DVec3::ONE,
        attenuation,
    }
}

/// A triangle cut from a unit sphere at (0, 0, −4): corners near `center` at angular size
/// `size`, with the sphere's normals.
fn sphere_triangle(rng: &mut Lcg, size: f64) -> ([DVec3; 3], [DVec3; 3]) {
    let c = rng.unit();
    let c = DVec3::new(c.x, c.y, c.z.abs()); // facing the eye
    let tangent = c.any_orthonormal_vector();
    let bitangent = c.cross(tangent);
    let n: [DVec3; 3] = std::array::from_fn(|k| {
        let a = k as f64 * 2.1 + rng.next();
        (c + size * (a.cos() * tangent + a.sin() * bitangent)).normalize()
    });
    (n.map(|v| v + DVec3::new(0.0, 0.0, -4.0)), n)
}

/// The bound holds on a sweep: triangle sizes, exponents, light kinds, both specular
/// models, the model's choices; sampled at 325 points of each triangle.
#[test]
fn the_bound_holds_on_a_sweep() {
    let mut rng = Lcg(7);
    let mut checked = 0;
    let mut tight = 0.0f64;
    let mut ratios = Vec::new();
    for case in 0..1200 {
        let size = [0.02, 0.05, 0.1, 0.2, 0.4][case % 5];
        let (p, n) = sphere_triangle(&mut rng, size);
        let position = rng.unit() * (1.5 + 4.0 * rng.next()) + DVec3::new(0.0, 0.0, -4.0);
        let direction = (DVec3::new(0.0, 0.0, -4.0) - position).normalize();
        let attenuation = if case % 3 == 0 {
            Attenuation::NONE
        } else {
            Attenuation {
                a: 0.5,
                b: 0.2,
                c: 0.05,
            }
        };
        let kind = match case % 4 {
            0 => LightKind::Directional {
                direction: -rng.unit(),
            },
            1 => LightKind::Point { position },
            2 => LightKind::Spot {
                position,
                direction,
                cutoff_deg: 20.0,
                inner_cutoff_deg: if case % 8 == 2 { 20.0 } else { 12.0 },
                exponent: 4.0,
            },
            _ => LightKind::Warn {
                position,
                direction,
                cutoff_deg: 30.0,
                exponent: 2.0,
                flaps: Flaps {
                    lo: DVec3::splat(-0.3),
                    hi: DVec3::splat(f64::INFINITY),
                },
            },
        };
        let lights = [
            light(kind, attenuation),
            light(
                LightKind::Point {
                    position: DVec3::new(2.0, 3.0, 1.0),
                },
                attenuation,
            ),
        ];
        // Every tenth case three times as bright: the sum clamps inside triangles.
        let mut lights = lights;
        if case % 10 == 3 {
            for l in &mut lights {
                l.diffuse *= 3.0;
                l.specular *= 3.0;
            }
        }
        let model = ModelChoices {
            specular: if case % 2 == 0 {
                SpecularModel::Phong
            } else {
                SpecularModel::Blinn
            },
            viewer: if case % 7 == 0 {
                Viewer::Infinite
            } else {
                Viewer::Local
            },
            attenuation_form: if case % 5 == 1 {
                AttenuationForm::Clamped
            } else {
                AttenuationForm::Plain
            },
            light_ambient: if case % 6 == 5 {
                LightAmbient::Constant
            } else {
                LightAmbient::Attenuated
            },
            ..ModelChoices::default()
        };
        let lighting = Lighting {
            global_ambient: DVec3::splat(0.1),
            lights: &lights,
            model,
            depth_cue: None,
            eye_to_world: glam::DMat3::IDENTITY,
        };
        let m = Material {
            ka: DVec3::splat(0.2),
            kd: DVec3::new(0.3, 0.5, 0.6),
            ks: DVec3::splat(0.5),
            ke: DVec3::ZERO,
            shininess: [1.0, 1.5, 8.0, 32.0, 128.0, 1000.0][case % 6],
        };
        let bound = gouraud_error_bound(&lighting, p, n, &m);
        let worst = measured(&lighting, p, n, &m);
        assert!(
            worst <= bound + 1e-12,
            "case {case}: measured {worst} > bound {bound} (size {size}, e {})",
            m.shininess
        );
        if bound.is_finite() && bound > 0.0 {
            checked += 1;
            tight = tight.max(worst / bound);
            ratios.push(worst / bound);
        }
    }
    // The sweep reaches triangles the bound covers, and the bound is not vacuous there.
    ratios.sort_by(f64::total_cmp);
    eprintln!(
        "{checked} triangles, measured / bound: largest {tight:.2}, median {:.2}",
        ratios[ratios.len() / 2]
    );
    assert!(checked > 800, "{checked}");
    assert!(
        tight > 0.1,
        "the bound is never within 10× of the measured error: {tight}"
    );
}

fn plane_lighting(lights: &[Light], viewer: Viewer) -> Lighting<'_> {
    Lighting {
        global_ambient: DVec3::splat(0.1),
        lights,
        model: ModelChoices {
            viewer,
            ..ModelChoices::default()
        },
        depth_cue: None,
        eye_to_world: glam::DMat3::IDENTITY,
    }
}

/// A flat-lit triangle (planar, one normal, a directional light, the viewer at infinity)
/// is lit the same everywhere: its bound is exactly zero.
#[test]
fn a_flat_lit_triangle_has_no_error() {
    let lights = [light(
        LightKind::Directional {
            direction: DVec3::new(0.3, -0.5, -0.8).normalize(),
        },
        Attenuation::NONE,
    )];
    let lighting = plane_lighting(&lights, Viewer::Infinite);
    let p = [
        DVec3::new(-1.0, -1.0, -5.0),
        DVec3::new(1.0, -1.0, -5.0),
        DVec3::new(0.0, 1.0, -5.0),
    ];
    let n = [DVec3::Z; 3];
    assert_eq!(
        gouraud_error_bound(&lighting, p, n, &Material::default()),
        0.0
    );
}

/// A highlight peaked inside a triangle whose corners see little of it: Gouraud misses it,
/// and the bound says so (at 8-bit scale).
#[test]
fn a_highlight_inside_is_caught() {
    let lights = [light(
        LightKind::Directional {
            direction: DVec3::NEG_Z,
        },
        Attenuation::NONE,
    )];
    let lighting = plane_lighting(&lights, Viewer::Infinite);
    let p = [
        DVec3::new(-1.0, -1.0, -5.0),
        DVec3::new(1.0, -1.0, -5.0),
        DVec3::new(0.0, 1.0, -5.0),
    ];
    // Normals tilted outwards: the interpolated normal faces the light near the centroid.
    let n = p.map(|q| (DVec3::new(q.x, q.y, 0.0) * 0.25 + DVec3::Z).normalize());
    let m = Material {
        shininess: 64.0,
        ks: DVec3::ONE,
        ..Material::default()
    };
    let worst = measured(&lighting, p, n, &m);
    let bound = gouraud_error_bound(&lighting, p, n, &m);
    assert!(worst > 0.3, "the test's highlight is real: {worst}");
    assert!(bound >= worst && bound > 1.0 / 255.0, "{bound}");
}

/// The bound is close to the error on smooth cases (a sphere's triangles of 0.05 rad, one
/// light): within 2.5× on the median triangle, so it promotes little that Gouraud would
/// shade well.
#[test]
fn the_bound_is_tight_on_smooth_triangles() {
    for (name, ks, e, viewer, dir) in [
        ("diffuse", 0.0, 1.0, Viewer::Infinite, true),
        ("spec32", 0.5, 32.0, Viewer::Infinite, true),
        ("spec32 local point", 0.5, 32.0, Viewer::Local, false),
        ("spec200 local point", 0.5, 200.0, Viewer::Local, false),
    ] {
        let kind = if dir {
            LightKind::Directional {
                direction: DVec3::new(-0.3, -0.2, -1.0).normalize(),
            }
        } else {
            LightKind::Point {
                position: DVec3::new(1.0, 1.5, 0.0),
            }
        };
        let lights = [Light {
            kind,
            ambient: DVec3::ZERO,
            diffuse: DVec3::splat(0.8),
            specular: DVec3::ONE,
            attenuation: Attenuation::NONE,
        }];
        let l = Lighting {
            global_ambient: DVec3::ZERO,
            lights: &lights,
            model: ModelChoices {
                viewer,
                ..ModelChoices::default()
            },
            depth_cue: None,
            eye_to_world: glam::DMat3::IDENTITY,
        };
        let m = Material {
            ka: DVec3::ZERO,
            kd: DVec3::splat(0.6),
            ks: DVec3::splat(ks),
            ke: DVec3::ZERO,
            shininess: e,
        };
        let mut ratios = vec![];
        for i in 0..200 {
            let a = i as f64 * 0.0314;
            let c = DVec3::new(0.6 * a.cos(), 0.6 * a.sin() * 0.5, 1.0).normalize();
            let t = c.any_orthonormal_vector();
            let b = c.cross(t);
            let n: [DVec3; 3] = std::array::from_fn(|k| {
                let g = k as f64 * 2.094 + 0.3;
                (c + 0.05 * (g.cos() * t + g.sin() * b)).normalize()
            });
            let p = n.map(|v| v + DVec3::new(0.0, 0.0, -4.0));
            let bound = gouraud_error_bound(&l, p, n, &m);
            let mut worst: f64 = 0.0;
            for u in 0..=20 {
                for w in 0..=20 - u {
                    let bb = [
                        u as f64 / 20.0,
                        w as f64 / 20.0,
                        1.0 - (u + w) as f64 / 20.0,
                    ];
                    let g: DVec3 = (0..3)
                        .map(|k| l.illuminate(p[k], n[k], l.view(p[k]), &m) * bb[k])
                        .sum();
                    let x = p[0] * bb[0] + p[1] * bb[1] + p[2] * bb[2];
                    let v = l.view(x);
                    let nn = (n[0] * bb[0] + n[1] * bb[1] + n[2] * bb[2]).normalize();
                    worst = worst.max((g - l.illuminate(x, nn, v, &m)).abs().max_element());
                }
            }
            if bound > 1e-6 {
                ratios.push(bound / worst.max(1e-12));
            }
        }
        ratios.sort_by(f64::total_cmp);
        let median = ratios[ratios.len() / 2];
        eprintln!(
            "{name}: bound / measured: median {median:.1}, p90 {:.1}",
            ratios[ratios.len() * 9 / 10]
        );
        assert!(
            median < 2.5,
            "{name}: the bound is {median:.1}× the error on a typical triangle"
        );
    }
}
