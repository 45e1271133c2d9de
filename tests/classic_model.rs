//! The fuller classic model of the seeds (issue 3): Warn's spotlight with cones and flaps,
//! depth cueing, both overflow modes, clamped attenuation, base-color materials with a
//! specular color and emission. Each feature renders validation-clean in every mode, agrees
//! with the f64 reference (tolerance as in reference_agreement.rs: 1/1024, a quarter of an
//! 8-bit step), and visibly changes the image against the same scene without it, so no check
//! can pass on a scene where the feature does nothing.

mod common;

use vkshade::eye::EyeScene;
use vkshade::frame::Frame;
use vkshade::shading::ShadingMode;

const TOLERANCE: f64 = 1.0 / 1024.0;

/// A sphere on a plane seen from above and in front, with `rest` (lights, shading, ...).
fn stage(rest: &str) -> String {
    format!(
        r#"
[image]
width = 160
height = 120
[camera]
eye = [0.0, 3.0, 6.0]
target = [0.0, 0.0, 0.0]
[shading]
global_ambient = [0.05, 0.05, 0.05]
{rest}
[[objects]]
shape = {{ kind = "sphere", segments = 32, rings = 16 }}
material = {{ ka = [0.2, 0.2, 0.2], kd = [0.7, 0.6, 0.5], ks = [0.5, 0.5, 0.5], shininess = 30.0 }}
[[objects]]
shape = {{ kind = "plane", size = 12.0, divisions = 24 }}
translate = [0.0, -1.0, 0.0]
material = {{ ka = [0.2, 0.2, 0.2], kd = [0.6, 0.7, 0.6], ks = [0.2, 0.2, 0.2], shininess = 10.0 }}
"#
    )
}

/// Renders every mode, checks each against the reference, and returns the frames.
fn check(text: &str, name: &str) -> Vec<Frame> {
    let scene = common::scene_from(text, None);
    let eye = EyeScene::new(&scene);
    let frames = common::render(&scene, &ShadingMode::LIT);
    for (&mode, frame) in ShadingMode::LIT.iter().zip(&frames) {
        let label = format!("{name}-{}", mode.name());
        common::save(frame, &label);
        let (coverage, mean) = common::coverage_and_mean(frame);
        assert!(
            coverage > 0.15 && mean > 0.02,
            "{label}: empty or black image"
        );
        let a = common::assert_agrees(&eye, frame, mode, 3, TOLERANCE, &label);
        assert!(
            a.compared >= 500,
            "{label}: only {} pixels compared",
            a.compared
        );
        eprintln!(
            "{label:>28}: {} pixels, max error {:.2e}",
            a.compared, a.max_error
        );
    }
    frames
}

/// Both variants agree with the reference, and the feature changes the Phong image by more
/// than `at_least` somewhere.
fn check_feature(with: &str, without: &str, name: &str, at_least: f64) {
    let a = check(with, name);
    let b = check(without, &format!("{name}-off"));
    let phong = ShadingMode::LIT
        .iter()
        .position(|&m| m == ShadingMode::Phong)
        .unwrap();
    let d = f64::from(a[phong].max_color_difference(&b[phong]));
    assert!(
        d > at_least,
        "{name}: the feature changes the image by only {d}"
    );
}

const WARN: &str = r#"
[[lights]]
kind = "warn"
position = [0.5, 4.0, 1.0]
direction = [-0.1, -1.0, -0.2]
exponent = 8.0
diffuse = [1.0, 0.9, 0.7]
specular = [1.0, 1.0, 1.0]
"#;

#[test]
fn warn_light_cone_and_flaps() {
    let cone_and_flaps =
        format!("{WARN}cutoff_deg = 28.0\nflaps = {{ x = [-2.0, 1.0], z = [-3.0, 1.5] }}\n");
    check_feature(
        &stage(&cone_and_flaps),
        &stage(WARN),
        "warn-cone-flaps",
        0.1,
    );
    // Flaps alone (no cone), and a cone alone: each leaves out what it need not test.
    check_feature(
        &stage(&format!("{WARN}flaps = {{ x = [-0.5, 9.0] }}\n")),
        &stage(WARN),
        "warn-flaps",
        0.1,
    );
    check_feature(
        &stage(&format!("{WARN}cutoff_deg = 20.0\n")),
        &stage(WARN),
        "warn-cone",
        0.1,
    );
}

#[test]
fn depth_cueing() {
    let light = r#"
[[lights]]
kind = "directional"
direction = [-0.3, -1.0, -0.4]
"#;
    let cue = format!(
        "{light}[depth_cue]\ncolor = [0.4, 0.45, 0.6]\nfront = 4.0\nback = 9.0\nfront_scale = 1.0\nback_scale = 0.1\n"
    );
    check_feature(&stage(&cue), &stage(light), "depth-cue", 0.2);
}

/// Three colored lights whose sum exceeds 1: clamping turns the highlight white, scaling
/// keeps its hue.
#[test]
fn overflow_clamp_and_scale() {
    let lights = r#"
[[lights]]
kind = "point"
position = [2.0, 3.0, 3.0]
diffuse = [1.6, 0.4, 0.2]
specular = [1.0, 0.6, 0.3]
[[lights]]
kind = "point"
position = [-2.0, 3.0, 3.0]
diffuse = [0.3, 1.2, 0.3]
[[lights]]
kind = "directional"
direction = [0.0, -1.0, -0.5]
diffuse = [0.5, 0.5, 1.4]
"#;
    let scaled = stage(&format!("overflow = \"scale\"\n{lights}"));
    let clamped = stage(&format!("overflow = \"clamp\"\n{lights}"));
    check_feature(&scaled, &clamped, "overflow", 0.2);
}

#[test]
fn clamped_attenuation() {
    // a = 0.1: the plain form brightens up to 10× near the light; the clamped form caps at 1.
    let light = r#"
[[lights]]
kind = "point"
position = [0.0, 1.6, 1.0]
diffuse = [0.3, 0.3, 0.3]
specular = [0.3, 0.3, 0.3]
attenuation = [0.1, 0.3, 0.1]
"#;
    check_feature(
        &stage(&format!("attenuation = \"clamped\"\n{light}")),
        &stage(&format!("attenuation = \"plain\"\n{light}")),
        "attenuation-clamped",
        0.2,
    );
}

/// Seed 000's base color and factors, a colored specular (Os, seed 002) and emission.
#[test]
fn base_color_material_specular_color_and_emission() {
    let scene = |material: &str| {
        format!(
            r#"
[image]
width = 200
height = 150
[camera]
eye = [0.0, 0.5, 3.0]
target = [0.0, 0.0, 0.0]
[shading]
global_ambient = [0.6, 0.6, 0.6]  # so the glossy preset (kd = 0) is not black in flat mode
[[objects]]
shape = {{ kind = "sphere", segments = 20, rings = 10 }}
material = {material}
[[lights]]
kind = "point"
position = [2.0, 3.0, 4.0]
"#
        )
    };
    check_feature(
        &scene("{ color = [1.0, 0.8, 0.0], ambient = 0.2, diffuse = 0.8, specular = 0.3, specular_color = [0.2, 0.5, 1.0], shininess = 20, ke = [0.1, 0.0, 0.15] }"),
        &scene("{ color = [1.0, 0.8, 0.0], ambient = 0.2, diffuse = 0.8, specular = 0.3, shininess = 20 }"),
        "material-base-color",
        0.1,
    );
    for preset in ["matte", "glossy", "plastic"] {
        check(
            &scene(&format!(
                "{{ preset = \"{preset}\", color = [0.9, 0.3, 0.2] }}"
            )),
            &format!("material-{preset}"),
        );
    }
}

/// Several objects and materials in one scene: the Cornell box's parts with per-part
/// overrides (assets/gallery/cornell.toml), plus a second, transformed object.
#[test]
fn cornell_box_parts_and_overrides() {
    let gallery = common::manifest_dir().join("assets/gallery/cornell.toml");
    let text = std::fs::read_to_string(&gallery).expect("assets/gallery/cornell.toml");
    // Smaller, and a torus placed with its own transform and material.
    let text = text.replace("width = 400\nheight = 400", "width = 200\nheight = 200")
        + "\n[[objects]]\nshape = { kind = \"torus\", major_radius = 60.0, minor_radius = 20.0 }\n\
           translate = [420.0, 420.0, 150.0]\nrotate_deg = [60.0, 0.0, 0.0]\n\
           material = { preset = \"plastic\", color = [0.2, 0.4, 0.9] }\n";
    let scene = vkshade::scene::parse(&text, &gallery, gallery.parent().unwrap())
        .unwrap_or_else(|e| panic!("{e}"));
    let part = |name: &str| {
        scene.objects[0]
            .parts
            .iter()
            .find(|p| p.name == name)
            .unwrap_or_else(|| panic!("no part {name}"))
            .material
    };
    assert_eq!(part("light").ke, glam::DVec3::ONE, "light panel emits");
    assert_eq!(
        part("back_wall").ke,
        glam::DVec3::ZERO,
        "walls do not (the .mtl says Ke 1)"
    );
    assert_eq!(part("red_wall").kd, glam::DVec3::new(0.63, 0.07, 0.05));
    assert_eq!(part("tall_block").shininess, 30.0);
    let eye = EyeScene::new(&scene);
    let frames = common::render(&scene, &ShadingMode::LIT);
    for (&mode, frame) in ShadingMode::LIT.iter().zip(&frames) {
        let label = format!("cornell-{}", mode.name());
        common::save(frame, &label);
        let a = common::assert_agrees(&eye, frame, mode, 3, TOLERANCE, &label);
        assert!(
            a.compared >= 1000,
            "{label}: only {} pixels compared",
            a.compared
        );
    }
    // The red wall is red and the green wall green (left and right of the image centre).
    let phong = &frames[2];
    let left = phong.pixel(15, 100);
    let right = phong.pixel(185, 100);
    assert!(
        left[0] > 2.0 * left[1] && left[0] > 0.2,
        "red wall: {left:?}"
    );
    assert!(
        right[1] > 2.0 * right[0] && right[1] > 0.2,
        "green wall: {right:?}"
    );
}

#[test]
fn part_materials_name_an_unknown_part() {
    let models = common::models();
    let text = "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\n[[objects]]\nmesh = \"cornell-box/cornell_box.obj\"\n\
                [objects.part_materials]\nlamp = { ke = [1, 1, 1] }\n";
    let err = vkshade::scene::parse(text, std::path::Path::new("box.toml"), &models)
        .expect_err("unknown part accepted")
        .to_string();
    for needle in [
        "box.toml",
        "objects[0].part_materials.lamp",
        "names no part",
        "red_wall",
    ] {
        assert!(err.contains(needle), "message lacks {needle:?}: {err}");
    }
}
