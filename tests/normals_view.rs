//! The normals mode, the debug view: the interpolated unit eye-space normal n as the color
//! n·0.5 + 0.5, unlit. Known answers on a sphere facing the camera, independent of the lights
//! and the material, agreement with the f64 reference's normal (tests/reference_agreement.rs
//! covers it with every mode), and the CLI by name, under validation.

mod common;

use vkshade::shading::ShadingMode;

fn sphere(light: &str, material: &str) -> String {
    format!(
        r#"
[image]
width = 96
height = 96
[camera]
eye = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
fov_y_deg = 40.0
[shading]
mode = "normals"
[[objects]]
shape = {{ kind = "sphere", segments = 48 }}
material = {material}
[[lights]]
{light}
"#
    )
}

const LAMP: &str = r#"kind = "point"
position = [2.0, 3.0, 4.0]
diffuse = [1.0, 1.0, 1.0]
specular = [1.0, 1.0, 1.0]"#;

const MATERIAL: &str =
    "{ ka = [0.2, 0.2, 0.2], kd = [0.7, 0.5, 0.3], ks = [0.5, 0.5, 0.5], shininess = 20.0 }";

#[test]
fn a_sphere_facing_the_camera_shows_its_normals() {
    let scene = common::scene_from(&sphere(LAMP, MATERIAL), None);
    let frame = common::render(&scene, &[ShadingMode::Normals]).remove(0);
    common::save(&frame, "normals-sphere");
    // The middle faces the camera: n = (0, 0, 1), the color (0.5, 0.5, 1).
    let middle = frame.pixel(48, 48);
    for (got, want) in middle[..3].iter().zip([0.5, 0.5, 1.0]) {
        assert!((got - want).abs() < 0.02, "middle {middle:?}");
    }
    assert_eq!(middle[3], 1.0, "covered");
    // Left of the middle the normal turns to −x, right to +x; up (row 0 is the top) to +y.
    let (left, right) = (frame.pixel(30, 48), frame.pixel(66, 48));
    let (up, down) = (frame.pixel(48, 30), frame.pixel(48, 66));
    assert!(left[0] < 0.4 && right[0] > 0.6, "x: {left:?} {right:?}");
    assert!(up[1] > 0.6 && down[1] < 0.4, "y: {up:?} {down:?}");
    // Unit normals: |2c − 1| = 1 wherever the sphere is.
    for y in 0..frame.height {
        for x in 0..frame.width {
            let p = frame.pixel(x, y);
            if p[3] > 0.5 {
                let n: f32 = p[..3].iter().map(|c| (2.0 * c - 1.0).powi(2)).sum();
                assert!(
                    (n.sqrt() - 1.0).abs() < 1e-3,
                    "({x}, {y}): |n| = {}",
                    n.sqrt()
                );
            }
        }
    }
    // The background is left as the clear color, alpha 0.
    assert_eq!(frame.pixel(0, 0)[3], 0.0);
}

/// Unlit: other lights and another material give the same image.
#[test]
fn the_view_ignores_lights_and_materials() {
    let lit = common::scene_from(&sphere(LAMP, MATERIAL), None);
    let other = common::scene_from(
        &sphere(
            r#"kind = "directional"
direction = [1.0, 0.0, 0.0]
diffuse = [0.1, 0.9, 0.2]"#,
            "{ kd = [0.1, 0.1, 0.1], ke = [0.3, 0.0, 0.0] }",
        ),
        None,
    );
    let a = common::render(&lit, &[ShadingMode::Normals]).remove(0);
    let b = common::render(&other, &[ShadingMode::Normals]).remove(0);
    assert_eq!(a.max_difference(&b), 0.0);
}

#[test]
fn render_draws_it_by_name_under_validation() {
    let dir = common::temp_folder("normals-cli");
    std::fs::write(dir.path().join("s.toml"), sphere(LAMP, MATERIAL)).unwrap();
    let o = common::run_render(
        dir.path(),
        &["s.toml", "--mode", "normals", "-o", "n.png", "--validate"],
    );
    common::assert_ok(&o);
    let png = image::open(dir.path().join("n.png")).unwrap().to_rgb8();
    let middle = png.get_pixel(48, 48);
    assert!(
        middle[2] >= 250 && (126..=130).contains(&middle[0]),
        "{middle:?}"
    );
    // --explain names its one pass; `all` is the lit modes, without it.
    let o = common::run_render(dir.path(), &["s.toml", "--mode", "normals", "--explain"]);
    let text = common::assert_ok(&o);
    assert!(text.contains("draw normals over every triangle"), "{text}");
    assert!(!ShadingMode::LIT.contains(&ShadingMode::Normals));
}
