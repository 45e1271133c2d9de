//! The real third-party meshes in assets/models load and render validation-clean in every
//! mode: suzanne's quads, beetle's missing .mtl, the Cornell box's materials, and the larger
//! teapot, fandisk and bunny.

mod common;

use vkshade::shading::ShadingMode;

/// A view of `mesh` lit by a directional light and a point light at `lamp`.
fn scene(
    mesh: &str,
    eye: [f64; 3],
    target: [f64; 3],
    far: f64,
    material: bool,
    lamp: [f64; 3],
) -> String {
    let material = if material {
        r#"material = { ka = [0.15, 0.15, 0.15], kd = [0.7, 0.6, 0.5], ks = [0.5, 0.5, 0.5], shininess = 30.0 }"#
    } else {
        ""
    };
    format!(
        r#"
[image]
width = 160
height = 120
[camera]
eye = {eye:?}
target = {target:?}
far = {far}
near = {near}
[[objects]]
mesh = "{mesh}"
{material}
[[lights]]
kind = "directional"
direction = [-0.3, -0.5, -1.0]
[[lights]]
kind = "point"
position = {lamp:?}
diffuse = [0.6, 0.6, 0.6]
specular = [0.3, 0.3, 0.3]
"#,
        near = far / 1000.0
    )
}

fn render_model(
    mesh: &str,
    eye: [f64; 3],
    target: [f64; 3],
    far: f64,
    material: bool,
) -> Vec<vkshade::frame::Frame> {
    render_lit(mesh, eye, target, far, material, eye)
}

fn render_lit(
    mesh: &str,
    eye: [f64; 3],
    target: [f64; 3],
    far: f64,
    material: bool,
    lamp: [f64; 3],
) -> Vec<vkshade::frame::Frame> {
    let models = common::models();
    let scene = common::scene_from(
        &scene(mesh, eye, target, far, material, lamp),
        Some(&models),
    );
    let frames = common::render(&scene, &ShadingMode::ALL);
    for (mode, frame) in ShadingMode::ALL.iter().zip(&frames) {
        let name = format!("model-{}-{}", mesh.replace(['/', '.'], "_"), mode.name());
        common::save(frame, &name);
        let (coverage, mean) = common::coverage_and_mean(frame);
        assert_eq!(frame.non_finite_count(), 0, "{name}");
        assert!(
            coverage > 0.05,
            "{name}: covers only {coverage:.3} of the image"
        );
        assert!(mean > 0.05, "{name}: black (mean {mean:.3})");
    }
    frames
}

#[test]
fn suzanne_quads_render() {
    render_model(
        "suzanne.obj",
        [-2.5, 1.8, 9.5],
        [-2.5, 1.25, 4.1],
        50.0,
        true,
    );
}

#[test]
fn beetle_with_missing_mtl_renders() {
    let loaded =
        vkshade::mesh::load_obj(&common::models().join("beetle.obj")).expect("beetle loads");
    assert!(
        loaded.warnings.iter().any(|w| w.contains(".mtl")),
        "no warning for the missing .mtl: {:?}",
        loaded.warnings
    );
    render_model(
        "beetle.obj",
        [0.6, 0.8, 1.3],
        [-0.04, 0.46, 0.19],
        20.0,
        false,
    );
}

#[test]
fn teapot_fandisk_and_bunny_render() {
    render_model("teapot.obj", [0.0, 5.0, 9.0], [0.2, 1.4, 0.0], 50.0, true);
    render_model(
        "fandisk.obj",
        [9.0, 20.0, 7.0],
        [2.4, 15.2, -1.3],
        100.0,
        true,
    );
    render_model(
        "stanford-bunny.obj",
        [0.0, 0.15, 0.3],
        [-0.02, 0.1, 0.0],
        10.0,
        true,
    );
}

#[test]
fn cornell_box_materials_show() {
    let lamp = [278.0, 500.0, 280.0]; // under the ceiling, inside the box
    let frames = render_lit(
        "cornell-box/cornell_box.obj",
        [278.0, 273.0, -800.0],
        [278.0, 273.0, 0.0],
        3000.0,
        false,
        lamp,
    );
    // The MTL gives the left wall Kd = (1,0,0) and the right wall Kd = (0,1,0).
    let phong = &frames[2];
    let reddish = phong
        .pixels
        .iter()
        .filter(|p| p[3] > 0.5 && p[0] > 0.2 && p[0] > 3.0 * p[1])
        .count();
    let greenish = phong
        .pixels
        .iter()
        .filter(|p| p[3] > 0.5 && p[1] > 0.2 && p[1] > 3.0 * p[0])
        .count();
    assert!(
        reddish > 200 && greenish > 200,
        "red wall {reddish} px, green wall {greenish} px"
    );
}
