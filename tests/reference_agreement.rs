//! The GPU image agrees with the f64 CPU evaluation of the same model, on sampled pixels away
//! from silhouettes (and, in flat mode, away from triangle edges), in every mode.
//!
//! Tolerance: 1/1024 in every channel of the float image, a quarter of an 8-bit step. The GPU
//! evaluates the same formulas in f32: on lavapipe the measured gap is ~1e-5 (the test prints
//! it); the bound leaves a 100× margin for other drivers' faster pow and normalize.

mod common;

use vkshade::eye::EyeScene;
use vkshade::shading::ShadingMode;

const TOLERANCE: f64 = 1.0 / 1024.0;

fn lights() -> &'static str {
    r#"
[[lights]]
kind = "point"
position = [3.0, 4.0, 5.0]
diffuse = [0.9, 0.9, 0.9]
specular = [1.0, 1.0, 1.0]
attenuation = [1.0, 0.01, 0.002]
[[lights]]
kind = "spot"
position = [-3.0, 2.0, 4.0]
direction = [0.6, -0.3, -0.8]
cutoff_deg = 35.0
exponent = 6.0
diffuse = [0.2, 0.3, 0.8]
specular = [0.3, 0.3, 0.6]
[[lights]]
kind = "directional"
direction = [0.2, -1.0, -0.3]
ambient = [0.05, 0.05, 0.05]
diffuse = [0.2, 0.15, 0.1]
specular = [0.2, 0.2, 0.2]
"#
}

fn check(text: &str, base: Option<&std::path::Path>, name: &str) {
    let scene = common::scene_from(text, base);
    let eye = EyeScene::new(&scene);
    let frames = common::render(&scene, &ShadingMode::ALL);
    for (&mode, frame) in ShadingMode::ALL.iter().zip(&frames) {
        common::save(frame, &format!("{name}-{}", mode.name()));
        let (coverage, mean) = common::coverage_and_mean(frame);
        assert!(
            coverage > 0.1 && mean > 0.05,
            "{name} {}: empty or black image",
            mode.name()
        );
        let a = common::assert_agrees(
            &eye,
            frame,
            mode,
            3,
            TOLERANCE,
            &format!("{name}-{}", mode.name()),
        );
        assert!(
            a.compared >= 200,
            "{name} {}: only {} pixels compared",
            mode.name(),
            a.compared
        );
        eprintln!(
            "{name} {:>8}: {} pixels, max error {:.2e}",
            mode.name(),
            a.compared,
            a.max_error
        );
    }
}

#[test]
fn sphere_agrees_with_reference_in_every_mode() {
    for specular in ["phong", "blinn"] {
        for flat_method in ["centroid", "vertex-average"] {
            let text = format!(
                r#"
[image]
width = 120
height = 90
[camera]
eye = [0.0, 0.5, 3.5]
target = [0.0, 0.0, 0.0]
[shading]
specular = "{specular}"
flat_method = "{flat_method}"
global_ambient = [0.1, 0.1, 0.1]
[[objects]]
shape = {{ kind = "sphere", segments = 20, rings = 10 }}
material = {{ ka = [0.2, 0.1, 0.1], kd = [0.8, 0.4, 0.3], ks = [0.6, 0.6, 0.6], shininess = 40.0 }}
{}"#,
                lights()
            );
            check(&text, None, &format!("sphere-{specular}-{flat_method}"));
        }
    }
}

#[test]
fn teapot_agrees_with_reference_in_every_mode() {
    let models = common::models();
    let text = format!(
        r#"
[image]
width = 320
height = 240
[camera]
eye = [0.0, 5.0, 9.0]
target = [0.2, 1.4, 0.0]
[shading]
specular = "blinn"
[[objects]]
mesh = "teapot.obj"
rotate_deg = [0.0, -30.0, 0.0]
material = {{ ka = [0.2, 0.2, 0.25], kd = [0.5, 0.6, 0.8], ks = [0.7, 0.7, 0.7], shininess = 60.0 }}
{}"#,
        lights()
    );
    check(&text, Some(&models), "teapot");
}

/// A floor seen at a grazing angle, two triangles, a point light just above it: interpolating
/// after the perspective divide visibly shifts the shading there, and both interpolation modes
/// must still agree with the reference, which models each.
#[test]
fn both_interpolation_modes_agree_with_reference_on_a_plane_in_perspective() {
    let scene_for = |interpolation: &str| {
        common::scene_from(
            &format!(
                r#"
[image]
width = 160
height = 120
[camera]
eye = [0.0, 2.0, -0.5]
target = [0.0, 0.0, -5.0]
fov_y_deg = 70.0
[shading]
interpolation = "{interpolation}"
[[objects]]
shape = {{ kind = "plane", size = 6.0, divisions = 1 }}
translate = [0.0, 0.0, -5.0]
material = {{ ka = [0.1, 0.1, 0.1], kd = [0.8, 0.7, 0.6], ks = [0.6, 0.6, 0.6], shininess = 20.0 }}
[[lights]]
kind = "point"
position = [-2.0, 0.5, -3.0]
attenuation = [1.0, 0.0, 0.2]
"#
            ),
            None,
        )
    };
    let modes = [
        ShadingMode::Flat,
        ShadingMode::Gouraud,
        ShadingMode::Phong,
        ShadingMode::Quadratic,
    ];
    let ctx = common::context();
    let mut frames = Vec::new();
    for interpolation in ["perspective", "screen-linear"] {
        let scene = scene_for(interpolation);
        let eye = EyeScene::new(&scene);
        let rendered = common::render_with(&ctx, &scene, &modes);
        for (&mode, frame) in modes.iter().zip(&rendered) {
            let name = format!("plane-{interpolation}-{}", mode.name());
            common::save(frame, &name);
            let a = common::assert_agrees(&eye, frame, mode, 3, TOLERANCE, &name);
            assert!(
                a.compared >= 500,
                "{name}: only {} pixels compared",
                a.compared
            );
            eprintln!(
                "{name}: {} pixels, max error {:.2e}",
                a.compared, a.max_error
            );
        }
        frames.push(rendered);
    }
    // So that the agreement above cannot hold vacuously: the modes really differ here, by far
    // more than the tolerance, except flat, which interpolates nothing.
    for (i, mode) in modes.iter().enumerate() {
        let diff = frames[0][i].max_color_difference(&frames[1][i]);
        eprintln!(
            "{}: perspective vs screen-linear differ by {diff:.4}",
            mode.name()
        );
        if *mode == ShadingMode::Flat {
            assert_eq!(diff, 0.0, "flat mode changed with the interpolation");
        } else {
            assert!(
                f64::from(diff) > 16.0 * TOLERANCE,
                "{}: the interpolation modes differ by only {diff}",
                mode.name()
            );
        }
    }
}
