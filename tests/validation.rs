//! Every shading mode × light type renders under the validation layer with zero messages, and
//! the image is lit (not black, not empty).

mod common;

use vkshade::shading::ShadingMode;

const LIGHTS: [(&str, &str); 3] = [
    (
        "point",
        r#"kind = "point"
position = [2.0, 3.0, 4.0]"#,
    ),
    (
        "directional",
        r#"kind = "directional"
direction = [-0.5, -1.0, -0.8]"#,
    ),
    (
        "spot",
        r#"kind = "spot"
position = [0.0, 0.0, 4.0]
direction = [0.0, 0.0, -1.0]
cutoff_deg = 25.0
exponent = 4.0"#,
    ),
];

fn scene(light: &str, specular: &str) -> String {
    format!(
        r#"
[image]
width = 96
height = 72
[camera]
eye = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
[shading]
specular = "{specular}"
global_ambient = [0.05, 0.05, 0.05]
[[objects]]
shape = {{ kind = "sphere", segments = 24 }}
material = {{ ka = [0.2, 0.2, 0.2], kd = [0.7, 0.5, 0.3], ks = [0.5, 0.5, 0.5], shininess = 20.0 }}
[[lights]]
{light}
diffuse = [1.0, 1.0, 1.0]
specular = [1.0, 1.0, 1.0]
"#
    )
}

#[test]
fn every_mode_and_light_type_renders_validation_clean() {
    for (name, light) in LIGHTS {
        for specular in ["phong", "blinn"] {
            let scene = common::scene_from(&scene(light, specular), None);
            let frames = common::render(&scene, &ShadingMode::ALL);
            for (mode, frame) in ShadingMode::ALL.iter().zip(&frames) {
                let (coverage, mean) = common::coverage_and_mean(frame);
                assert_eq!(frame.non_finite_count(), 0);
                assert!(
                    coverage > 0.2,
                    "{name}/{}: sphere covers only {coverage:.2} of the image",
                    mode.name()
                );
                assert!(
                    mean > 0.05,
                    "{name}/{}: lit sphere is black (mean {mean:.3})",
                    mode.name()
                );
            }
        }
    }
}

#[test]
fn validation_messages_reach_the_report() {
    // Proves the messenger works, so a clean report above means something.
    let ctx = common::context();
    assert!(ctx.validation_report().is_clean());
    ctx.provoke_validation_error();
    let report = ctx.validation_report();
    assert!(
        report.errors >= 1,
        "the layer did not report a zero-sized buffer: {report:?}"
    );
    assert!(
        report.messages.iter().any(|m| m.contains("size")),
        "{report:?}"
    );
}

#[test]
fn several_renders_in_a_row_stay_clean() {
    // Re-recording and resubmitting the same targets exercises the render pass dependencies
    // under synchronization validation.
    let scene = common::scene_from(&scene(LIGHTS[0].1, "phong"), None);
    let frames = common::render(
        &scene,
        &[
            ShadingMode::Phong,
            ShadingMode::Flat,
            ShadingMode::Phong,
            ShadingMode::Gouraud,
        ],
    );
    let diff = frames[0]
        .pixels
        .iter()
        .zip(&frames[2].pixels)
        .map(|(a, b)| (a[0] - b[0]).abs())
        .fold(0.0, f32::max);
    assert!(
        diff < 1e-6,
        "the same mode rendered twice differs by {diff}"
    );
}
