//! The seeds' worked problems (seed 001, "Computing local illumination - Problems"): N·L,
//! (R·V)^4 and (N·H)^4, derived by hand, checked against the f64 reference and against the GPU
//! (a tiny Phong-mode render whose center pixel sees the given point with the given normal).
//!
//! (a) eye (0,0,0), light (0,4,0), N = (−1,0,0), e = 4, P = (1,1,0)
//!     L = (−1,3,0)/√10, V = (−1,−1,0)/√2
//!     N·L = 1/√10
//!     R = 2(N·L)N − L = (−1,−3,0)/√10, R·V = 4/√20, (R·V)^4 = 16²/20² = 0.64
//!     L·V = −2/√20, |L+V|² = 2 + 2 L·V, N·H = (N·L + N·V)/|L+V| = (1/√10 + 1/√2)/√(2 − 4/√20)
//! (b) eye (0,0,0), light (2,4,7), N = (0,0,1), e = 4, P = (5,1,−2)
//!     L = (−3,3,9)/√99, V = (−5,−1,2)/√30
//!     N·L = 9/√99
//!     R = (3,−3,9)/√99, R·V = 6/√2970, (R·V)^4 = 1296/2970²
//!     L·V = 30/√2970, N·V = 2/√30, N·H = (9/√99 + 2/√30)/√(2 + 60/√2970)

mod common;

use glam::DVec3;
use vkshade::reference::Lighting;
use vkshade::scene::{Attenuation, Light, LightKind, Material};
use vkshade::shading::{ShadingMode, SpecularModel};

struct Problem {
    name: &'static str,
    light: [f64; 3],
    normal: [f64; 3],
    point: [f64; 3],
    /// Rotation (degrees, XYZ) that turns the +y plane normal into `normal`.
    rotate_deg: [f64; 3],
    n_dot_l: f64,
    r_dot_v_4: f64,
    n_dot_h_4: f64,
}

fn problems() -> [Problem; 2] {
    let s = f64::sqrt;
    [
        Problem {
            name: "a",
            light: [0.0, 4.0, 0.0],
            normal: [-1.0, 0.0, 0.0],
            point: [1.0, 1.0, 0.0],
            rotate_deg: [0.0, 0.0, 90.0],
            n_dot_l: 1.0 / s(10.0),
            r_dot_v_4: 0.64,
            n_dot_h_4: ((1.0 / s(10.0) + 1.0 / s(2.0)) / s(2.0 - 4.0 / s(20.0))).powi(4),
        },
        Problem {
            name: "b",
            light: [2.0, 4.0, 7.0],
            normal: [0.0, 0.0, 1.0],
            point: [5.0, 1.0, -2.0],
            rotate_deg: [90.0, 0.0, 0.0],
            n_dot_l: 9.0 / s(99.0),
            r_dot_v_4: 1296.0 / (2970.0 * 2970.0),
            n_dot_h_4: ((9.0 / s(99.0) + 2.0 / s(30.0)) / s(2.0 + 60.0 / s(2970.0))).powi(4),
        },
    ]
}

/// Materials that isolate one term each: (name, material, specular model).
fn terms() -> [(&'static str, Material, SpecularModel); 3] {
    let only = |kd: f64, ks: f64| Material {
        ka: DVec3::ZERO,
        kd: DVec3::splat(kd),
        ks: DVec3::splat(ks),
        ke: DVec3::ZERO,
        shininess: 4.0,
    };
    [
        ("N·L", only(1.0, 0.0), SpecularModel::Phong),
        ("(R·V)^4", only(0.0, 1.0), SpecularModel::Phong),
        ("(N·H)^4", only(0.0, 1.0), SpecularModel::Blinn),
    ]
}

fn expected(p: &Problem) -> [f64; 3] {
    [p.n_dot_l, p.r_dot_v_4, p.n_dot_h_4]
}

#[test]
fn hand_derivation_matches_f64_reference() {
    for p in problems() {
        let light = Light {
            kind: LightKind::Point {
                position: DVec3::from(p.light),
            },
            ambient: DVec3::ZERO,
            diffuse: DVec3::ONE,
            specular: DVec3::ONE,
            attenuation: Attenuation::NONE,
        };
        let point = DVec3::from(p.point);
        let v = (DVec3::ZERO - point).normalize();
        for ((term, material, specular), want) in terms().into_iter().zip(expected(&p)) {
            let lighting = Lighting::new(DVec3::ZERO, std::slice::from_ref(&light), specular);
            let got = lighting.illuminate(point, DVec3::from(p.normal), v, &material);
            assert!(
                (got.x - want).abs() < 1e-12,
                "problem {} {term}: reference {} vs hand {want}",
                p.name,
                got.x
            );
        }
    }
}

#[test]
fn hand_derivation_matches_gpu() {
    for p in problems() {
        for ((term, m, specular), want) in terms().into_iter().zip(expected(&p)) {
            let spec = match specular {
                SpecularModel::Phong => "phong",
                SpecularModel::Blinn => "blinn",
            };
            // The camera sits at the problem's eye and looks at P, so the center pixel of an
            // odd-sized image sees P; a plane through P carries the normal N.
            let text = format!(
                r#"
[image]
width = 5
height = 5
[camera]
eye = [0.0, 0.0, 0.0]
target = {point:?}
up = [0.0, 0.0, 1.0]
fov_y_deg = 10.0
near = 0.01
far = 100.0
[shading]
specular = "{spec}"
global_ambient = [0.0, 0.0, 0.0]
[[objects]]
shape = {{ kind = "plane", size = 4.0 }}
translate = {point:?}
rotate_deg = {rot:?}
material = {{ ka = [0.0, 0.0, 0.0], kd = {kd:?}, ks = {ks:?}, shininess = 4.0 }}
[[lights]]
kind = "point"
position = {light:?}
diffuse = [1.0, 1.0, 1.0]
specular = [1.0, 1.0, 1.0]
"#,
                point = p.point,
                rot = p.rotate_deg,
                kd = m.kd.to_array(),
                ks = m.ks.to_array(),
                light = p.light,
            );
            let scene = common::scene_from(&text, None);
            let frame = &common::render(&scene, &[ShadingMode::Phong])[0];
            let got = frame.pixel(2, 2);
            assert!(
                got[3] > 0.5,
                "problem {}: the plane does not cover the center pixel",
                p.name
            );
            // f32 on the GPU: agreement to ~1e-6 relative, far below one 8-bit step.
            let tolerance = 2e-5 + 1e-4 * want;
            for channel in &got[..3] {
                assert!(
                    (*channel as f64 - want).abs() < tolerance,
                    "problem {} {term}: GPU {channel} vs hand {want}",
                    p.name,
                );
            }
        }
    }
}
