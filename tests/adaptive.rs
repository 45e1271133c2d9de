//! The adaptive mode: its GPU pass sorts triangles as the f64 criterion does (a triangle with a
//! highlight inside is promoted, a flat-lit one is not), and its image keeps the criterion's
//! promise: wherever a triangle was shaded per vertex, the image is within that triangle's bound
//! (and so within the tolerance) of Phong's, on a sweep of tessellations, exponents and lights.
//! Also `render --promotion-map`, and the tolerance's range in scene files.

mod common;

use vkshade::adaptive::TriangleSort;
use vkshade::eye::EyeScene;
use vkshade::frame::Frame;
use vkshade::gpu::Renderer;
use vkshade::reference::Reference;
use vkshade::scene::Scene;
use vkshade::shading::ShadingMode;

/// Render `scene` in the adaptive mode; the frame and the GPU's sort, by object.
fn adaptive(scene: &Scene) -> (Frame, Vec<Vec<TriangleSort>>) {
    let ctx = common::context();
    let eye = EyeScene::new(scene);
    let result = {
        let mut renderer = Renderer::new(&ctx, &eye, &[ShadingMode::Adaptive]).unwrap();
        let frame = renderer.render(ShadingMode::Adaptive).unwrap();
        (
            frame,
            vkshade::adaptive::sort(&renderer.triangle_values().unwrap()),
        )
    };
    common::assert_validation_clean(&ctx);
    result
}

fn plane_scene(light: &str, shading: &str) -> Scene {
    common::scene_from(
        &format!(
            r#"
[image]
width = 96
height = 96
[camera]
eye = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
[shading]
mode = "adaptive"
{shading}
[[objects]]
shape = {{ kind = "plane", size = 3.0, divisions = 1 }}
rotate_deg = [90.0, 0.0, 0.0]
material = {{ ka = [0.1, 0.1, 0.1], kd = [0.5, 0.5, 0.5], ks = [0.8, 0.8, 0.8], shininess = 80.0 }}
{light}
"#
        ),
        None,
    )
}

#[test]
fn a_highlight_inside_is_promoted_and_a_flat_lit_triangle_is_not() {
    // A point light just in front of the plane's middle: the highlight peaks inside both of
    // its two triangles, far from every corner.
    let lit = plane_scene(
        "[[lights]]\nkind = \"point\"\nposition = [0.2, 0.1, 1.0]\n",
        "",
    );
    let (frame, sort) = adaptive(&lit);
    common::save(&frame, "adaptive-highlight");
    assert_eq!(sort.len(), 1);
    assert_eq!(sort[0].len(), 2);
    assert!(
        sort[0]
            .iter()
            .all(|t| t.per_fragment && t.bound > 1.0 / 255.0),
        "{sort:?}"
    );
    let eye = EyeScene::new(&lit);
    let reference = Reference::new(&eye);
    for (gpu, cpu) in sort[0].iter().zip(&reference.gouraud_error_bounds()[0]) {
        assert!(
            *cpu > 1.0 / 255.0,
            "the f64 criterion promotes it too: {cpu}"
        );
        let _ = gpu;
    }
    // The same plane under a directional light, without a highlight, seen from infinitely far:
    // lit the same everywhere, so its bound is 0 and it stays per vertex even at tolerance 0.
    let flat = plane_scene(
        "[[lights]]\nkind = \"directional\"\ndirection = [0.3, -0.4, -1.0]\nspecular = [0.0, 0.0, 0.0]\n",
        "viewer = \"infinite\"\nadaptive_tolerance = 0.0",
    );
    let (frame, sort) = adaptive(&flat);
    common::save(&frame, "adaptive-flat-lit");
    assert!(
        sort[0].iter().all(|t| !t.per_fragment && t.bound == 0.0),
        "{sort:?}"
    );
}

fn sphere_scene(segments: u32, shininess: f64, lights: &str, extra: &str) -> Scene {
    common::scene_from(
        &format!(
            r#"
[image]
width = 160
height = 120
[camera]
eye = [0.0, 0.4, 3.2]
target = [0.0, 0.0, 0.0]
[shading]
mode = "adaptive"
{extra}
[[objects]]
shape = {{ kind = "sphere", segments = {segments}, rings = {rings} }}
material = {{ ka = [0.2, 0.1, 0.1], kd = [0.6, 0.3, 0.2], ks = [0.7, 0.7, 0.7], shininess = {shininess} }}
[[objects]]
shape = {{ kind = "plane", size = 6.0, divisions = 6 }}
translate = [0.0, -1.0, 0.0]
material = {{ ka = [0.1, 0.1, 0.1], kd = [0.4, 0.4, 0.45], ks = [0.3, 0.3, 0.3], shininess = 12.0 }}
{lights}
"#,
            rings = segments / 2
        ),
        None,
    )
}

const POINT: &str = r#"
[[lights]]
kind = "point"
position = [2.0, 3.0, 3.0]
attenuation = [1.0, 0.05, 0.01]
"#;
const SPOT: &str = r#"
[[lights]]
kind = "spot"
position = [-1.5, 2.5, 1.5]
direction = [0.5, -1.0, -0.5]
cutoff_deg = 25.0
inner_cutoff_deg = 15.0
exponent = 3.0
diffuse = [0.3, 0.4, 0.9]
"#;
const DIRECTIONAL: &str = r#"
[[lights]]
kind = "directional"
direction = [-0.4, -0.6, -1.0]
diffuse = [0.3, 0.3, 0.3]
specular = [0.5, 0.5, 0.5]
"#;

/// On every pixel whose center lies well inside a triangle the GPU shaded per vertex, the
/// adaptive image is within that triangle's bound of the f64 Phong evaluation there; the GPU
/// sorts as the f64 criterion does except within a hair of the tolerance.
#[test]
fn the_image_keeps_the_bound_on_a_sweep() {
    let cases = [
        (8, 10.0, POINT, ""),
        (16, 60.0, POINT, ""),
        (32, 300.0, POINT, "specular = \"blinn\""),
        (24, 30.0, SPOT, ""),
        (48, 120.0, DIRECTIONAL, "adaptive_tolerance = 3.0"),
        (
            64,
            20.0,
            &[POINT, SPOT, DIRECTIONAL].concat(),
            "light_ambient = \"constant\"",
        ),
        (
            12,
            40.0,
            &[POINT, DIRECTIONAL].concat(),
            "two_sided = true\nattenuation = \"clamped\"",
        ),
    ];
    let mut promoted_somewhere = false;
    let mut per_vertex_somewhere = false;
    for (i, (segments, shininess, lights, extra)) in cases.iter().enumerate() {
        let scene = sphere_scene(*segments, *shininess, lights, extra);
        let (frame, sort) = adaptive(&scene);
        common::save(&frame, &format!("adaptive-sweep-{i}"));
        let eye = EyeScene::new(&scene);
        let reference = Reference::new(&eye);
        let tolerance = eye.adaptive_tolerance / 255.0;
        // The GPU's sort is the f64 criterion's, in f32.
        for (gpu, cpu) in sort
            .iter()
            .flatten()
            .zip(reference.gouraud_error_bounds().iter().flatten())
        {
            let near_threshold = (cpu - tolerance).abs() <= 1e-3 * tolerance.max(*cpu);
            if !near_threshold && cpu.is_finite() {
                assert_eq!(
                    gpu.per_fragment,
                    *cpu > tolerance,
                    "case {i}: gpu {gpu:?}, f64 {cpu}"
                );
            }
            promoted_somewhere |= gpu.per_fragment;
            per_vertex_somewhere |= !gpu.per_fragment;
        }
        let mut checked = 0;
        let mut worst = 0.0f64;
        for y in 0..eye.height {
            for x in 0..eye.width {
                let Some(hit) = reference.hit(x as f64 + 0.5, y as f64 + 0.5) else {
                    continue;
                };
                let t = sort[hit.draw][hit.triangle];
                // Away from edges, where the rasteriser and the ray may pick different triangles.
                if t.per_fragment || hit.barycentric.iter().any(|&b| b < 0.02) {
                    continue;
                }
                let phong = reference.shade(&hit, ShadingMode::Phong);
                let got = frame.pixels[(y * eye.width + x) as usize];
                let error = (0..3)
                    .map(|c| (f64::from(got[c]) - phong[c]).abs())
                    .fold(0.0, f64::max);
                // f32 evaluation on the GPU: a few 1e-5 (tests/reference_agreement.rs).
                assert!(
                    error <= f64::from(t.bound) + 1e-3,
                    "case {i}, pixel {x},{y}: |adaptive − Phong| = {error} > bound {}",
                    t.bound
                );
                assert!(f64::from(t.bound) <= tolerance, "{t:?}");
                worst = worst.max(error);
                checked += 1;
            }
        }
        eprintln!(
            "case {i}: {checked} per-vertex pixels, largest |adaptive − Phong| {:.2} steps",
            worst * 255.0
        );
    }
    assert!(promoted_somewhere && per_vertex_somewhere);
}

/// `render --promotion-map` writes, with the image, a map where the promoted triangles are
/// orange and the others blue; without the adaptive mode it refuses and writes nothing.
#[test]
fn render_writes_a_promotion_map() {
    let dir = tempfile::tempdir().unwrap();
    let text = r#"
[image]
width = 160
height = 120
[camera]
eye = [0.0, 0.4, 3.2]
target = [0.0, 0.0, 0.0]
[shading]
mode = "adaptive"
[[objects]]
shape = { kind = "sphere", segments = 48, rings = 24 }
material = { ka = [0.2, 0.1, 0.1], kd = [0.6, 0.3, 0.2], ks = [0.7, 0.7, 0.7], shininess = 60.0 }
[[lights]]
kind = "point"
position = [2.0, 3.0, 3.0]
"#;
    std::fs::write(dir.path().join("s.toml"), text).unwrap();
    let o = common::run_render(
        dir.path(),
        &[
            "s.toml",
            "-o",
            "a.png",
            "--promotion-map",
            "map.png",
            "--validate",
        ],
    );
    common::assert_ok(&o);
    let map = image::open(dir.path().join("map.png")).unwrap().to_rgb8();
    let (mut orange, mut blue) = (0, 0);
    for p in map.pixels() {
        orange += usize::from(i32::from(p[0]) > i32::from(p[2]) + 40);
        blue += usize::from(i32::from(p[2]) > i32::from(p[0]) + 40);
    }
    assert!(orange > 200 && blue > 200, "orange {orange}, blue {blue}");
    assert!(dir.path().join("a.png").is_file());

    let o = common::run_render(
        dir.path(),
        &[
            "s.toml",
            "--mode",
            "phong",
            "-o",
            "b.png",
            "--promotion-map",
            "m2.png",
        ],
    );
    let err = common::assert_fails(&o);
    assert!(
        err.contains("--promotion-map") && err.contains("adaptive"),
        "{err}"
    );
    assert!(!dir.path().join("b.png").exists() && !dir.path().join("m2.png").exists());
}

/// The tolerance is held to its range, and the message names the field and the range.
#[test]
fn adaptive_tolerance_out_of_range() {
    for value in ["-1.0", "256.0", "nan"] {
        common::scene_text::assert_error(
            &common::scene_text::with_camera(&format!("[shading]\nadaptive_tolerance = {value}\n")),
            &["shading.adaptive_tolerance", "8-bit steps from 0", "255"],
        );
    }
}
