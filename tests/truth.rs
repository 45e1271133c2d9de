//! The ground-truth image: exact surfaces agree with their closed forms, the mesh path agrees
//! with a finely tessellated mesh, coverage marks interiors and silhouettes, and the output
//! does not depend on the thread count. CPU only.
//!
//! `cargo test --release --test truth -- --nocapture` prints how long 512×512 truths take.

mod common;

use std::path::Path;
use std::time::Instant;

use glam::DVec3;
use vkshade::eye::EyeScene;
use vkshade::reference::{render_truth, Lighting, Reference, Truth, TruthOptions};
use vkshade::scene::{self, Scene};
use vkshade::shading::ShadingMode;

fn parse(text: &str, base: &Path) -> Scene {
    scene::parse(text, Path::new("t.toml"), base).unwrap_or_else(|e| panic!("{e}"))
}

/// `count` point lights spread around the scene, dimmed so their sum stays inside [0, 1].
fn lights(count: usize) -> String {
    (0..count)
        .map(|i| {
            let a = i as f64 * 2.399_963; // the golden angle, for an even spread
            let s = 0.9 / count as f64;
            format!(
                r#"
[[lights]]
kind = "point"
position = [{:.3}, {:.3}, {:.3}]
ambient = [0.02, 0.02, 0.02]
diffuse = [{s:.4}, {s:.4}, {s:.4}]
specular = [{s:.4}, {s:.4}, {s:.4}]
attenuation = [1.0, 0.01, 0.002]
"#,
                4.0 * a.cos(),
                2.0 + (i % 3) as f64,
                4.0 * a.sin() + 2.0
            )
        })
        .collect()
}

fn sphere_scene(width: u32, height: u32, segments: u32, light_count: usize) -> String {
    format!(
        r#"
[image]
width = {width}
height = {height}
background = [0.1, 0.2, 0.3]
[camera]
eye = [0.3, 0.6, 3.5]
target = [0.0, 0.0, 0.0]
[shading]
global_ambient = [0.1, 0.1, 0.1]
[[objects]]
shape = {{ kind = "sphere", segments = {segments}, rings = {} }}
translate = [0.1, -0.05, 0.0]
material = {{ ka = [0.2, 0.1, 0.1], kd = [0.8, 0.4, 0.3], ks = [0.6, 0.6, 0.6], shininess = 40.0 }}
{}"#,
        segments / 2,
        lights(light_count)
    )
}

/// The color of the ray through (x, y) from the sphere's closed form in eye space: centre c,
/// radius 1 (the object is only translated, the view is rigid), t = m − √(m² − |c|² + 1).
fn closed_form_sample(eye: &EyeScene, r: &Reference, x: f64, y: f64) -> Option<DVec3> {
    let draw = &eye.draws[0];
    let c = draw.model_view.transform_point3(DVec3::ZERO);
    let dir = r.ray(x, y).dir;
    let m = dir.dot(c);
    let disc = m * m - c.length_squared() + 1.0;
    if disc < 0.0 {
        return None;
    }
    let p = dir * (m - disc.sqrt());
    let lighting = Lighting::of(eye);
    Some(lighting.illuminate(p, p - c, (-p).normalize(), &draw.material))
}

fn index(t: &Truth, x: u32, y: u32) -> usize {
    (y * t.width + x) as usize
}

fn max_diff(a: [f64; 3], b: DVec3) -> f64 {
    (DVec3::from_array(a) - b).abs().max_element()
}

#[test]
fn sphere_truth_equals_the_closed_form() {
    let (w, h) = (64, 48);
    let scene = parse(&sphere_scene(w, h, 16, 3), Path::new("."));
    let eye = EyeScene::new(&scene);
    let r = Reference::new(&eye);
    for n in [1u32, 3] {
        let truth = render_truth(
            &eye,
            &TruthOptions {
                samples_per_axis: n,
            },
        );
        let mut worst = 0.0f64;
        for y in 0..h {
            for x in 0..w {
                let mut sum = DVec3::ZERO;
                let mut hits = 0;
                for j in 0..n {
                    for i in 0..n {
                        let sx = x as f64 + (i as f64 + 0.5) / n as f64;
                        let sy = y as f64 + (j as f64 + 0.5) / n as f64;
                        match closed_form_sample(&eye, &r, sx, sy) {
                            Some(c) => {
                                sum += c;
                                hits += 1;
                            }
                            None => sum += eye.background,
                        }
                    }
                }
                let k = index(&truth, x, y);
                let want = sum / (n * n) as f64;
                if hits == 0 {
                    assert_eq!(truth.color[k], eye.background.to_array(), "{x}, {y}");
                }
                worst = worst.max(max_diff(truth.color[k], want));
                assert_eq!(
                    truth.coverage[k],
                    (hits as f64 / (n * n) as f64) as f32,
                    "coverage at {x}, {y}"
                );
            }
        }
        eprintln!("{n}×{n}: largest gap to the closed form {worst:.2e}");
        assert!(worst < 1e-9, "{n}×{n}: {worst:e}");
    }
}

/// With the shape removed, the same draw goes through the mesh path: a 512-segment sphere
/// shaded with interpolated normals is within 1e-3 of the exact sphere inside the silhouette.
#[test]
fn fine_sphere_mesh_agrees_with_the_exact_sphere() {
    let scene = parse(&sphere_scene(96, 72, 512, 3), Path::new("."));
    let exact_eye = EyeScene::new(&scene);
    let mut mesh_eye = exact_eye.clone();
    for d in &mut mesh_eye.draws {
        d.shape = None;
    }
    let options = TruthOptions::default();
    let exact = render_truth(&exact_eye, &options);
    let mesh = render_truth(&mesh_eye, &options);
    let mut worst = 0.0f64;
    let mut compared = 0;
    for y in 0..exact.height {
        for x in 0..exact.width {
            if exact.interior(x, y) && mesh.interior(x, y) {
                let k = index(&exact, x, y);
                worst = worst.max(max_diff(exact.color[k], DVec3::from_array(mesh.color[k])));
                compared += 1;
            }
        }
    }
    eprintln!("mesh vs exact sphere: {compared} interior pixels, largest gap {worst:.2e}");
    assert!(compared > 1000, "{compared}");
    assert!(worst < 1e-3, "{worst:e}");
}

#[test]
fn coverage_marks_interior_and_silhouette() {
    let (w, h) = (64, 48);
    let scene = parse(&sphere_scene(w, h, 32, 1), Path::new("."));
    let eye = EyeScene::new(&scene);
    let truth = render_truth(&eye, &TruthOptions::default());
    // The projected centre of the sphere, and the image corner.
    let (cx, cy) = (w / 2, h / 2);
    assert!(truth.interior(cx, cy) && !truth.silhouette(cx, cy));
    assert_eq!(truth.coverage[index(&truth, 0, 0)], 0.0);
    assert!(!truth.interior(0, 0) && !truth.silhouette(0, 0));
    assert_eq!(truth.color[0], eye.background.to_array());
    // Along the middle row, the first pixel touched from the left is a partial one.
    let first = (0..w)
        .find(|&x| truth.coverage[index(&truth, x, cy)] > 0.0)
        .expect("the row meets the sphere");
    assert!(truth.silhouette(first, cy), "pixel {first}");
    let frame = truth.to_frame();
    let k = index(&truth, first, cy);
    assert_eq!(frame.pixels[k][3], truth.coverage[k]);
    assert_eq!(frame.pixels[k][0], truth.color[k][0] as f32);
}

/// A torus seen down its axis: the hole shows the background, the tube is covered, and every
/// covered pixel is finite and lit.
#[test]
fn torus_hole_is_background() {
    let text = format!(
        r#"
[image]
width = 64
height = 64
background = [0.0, 0.0, 1.0]
[camera]
eye = [0.0, 6.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
[[objects]]
shape = {{ kind = "torus", major_radius = 1.0, minor_radius = 0.3 }}
material = {{ kd = [1.0, 1.0, 0.0] }}
{}"#,
        lights(2)
    );
    let scene = parse(&text, Path::new("."));
    let eye = EyeScene::new(&scene);
    let truth = render_truth(&eye, &TruthOptions::default());
    let centre = index(&truth, 32, 32);
    assert_eq!(truth.coverage[centre], 0.0);
    assert_eq!(truth.color[centre], [0.0, 0.0, 1.0]);
    // fov 45° at distance 6 (the top of the tube at 5.7): the tube's centre line at radius 1
    // lies ~12.9 pixels from the image centre.
    assert!(truth.interior(32 + 13, 32) && truth.interior(32, 32 - 13));
    assert!(truth.color.iter().flatten().all(|c| c.is_finite()));
    assert!(truth.to_frame().non_finite_count() == 0);
}

/// The teapot, on a floor (an exact plane) where `floor` is set.
fn teapot_scene(models: &Path, width: u32, height: u32, floor: bool) -> Scene {
    let floor = if floor {
        "[[objects]]\nshape = { kind = \"plane\", size = 8.0 }"
    } else {
        ""
    };
    let text = format!(
        r#"
[image]
width = {width}
height = {height}
[camera]
eye = [0.0, 5.0, 9.0]
target = [0.2, 1.4, 0.0]
[shading]
specular = "blinn"
[[objects]]
mesh = "teapot.obj"
rotate_deg = [0.0, -30.0, 0.0]
material = {{ ka = [0.2, 0.2, 0.25], kd = [0.5, 0.6, 0.8], ks = [0.7, 0.7, 0.7], shininess = 60.0 }}
{floor}
{}"#,
        lights(3)
    );
    parse(&text, models)
}

/// One subsample per pixel on a mesh is exactly the ray caster's Phong at the pixel centre.
#[test]
fn teapot_truth_is_exact_phong_on_the_mesh() {
    let models = common::models();
    let scene = teapot_scene(&models, 80, 60, true);
    let eye = EyeScene::new(&scene);
    let truth = render_truth(
        &eye,
        &TruthOptions {
            samples_per_axis: 1,
        },
    );
    let r = Reference::new(&eye);
    let floor = eye.draws.len() - 1;
    let mut teapot = 0;
    for y in 0..truth.height {
        for x in 0..truth.width {
            let k = index(&truth, x, y);
            let Some(hit) = r.hit(x as f64 + 0.5, y as f64 + 0.5) else {
                continue;
            };
            // The ray caster sees the plane's mesh; the truth its exact square (the same
            // flat surface, so only the teapot's pixels are compared).
            if hit.draw != floor {
                assert_eq!(truth.coverage[k], 1.0);
                let want = r.shade(&hit, ShadingMode::Phong);
                assert!(max_diff(truth.color[k], want) < 1e-12, "pixel {x}, {y}");
                teapot += 1;
            }
        }
    }
    assert!(teapot > 300, "{teapot}");
}

#[test]
fn output_does_not_depend_on_thread_count() {
    let scene = parse(&sphere_scene(40, 30, 16, 2), Path::new("."));
    let eye = EyeScene::new(&scene);
    let options = TruthOptions::default();
    let many = render_truth(&eye, &options);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool")
        .install(|| render_truth(&eye, &options));
    assert_eq!(many, one);
}

/// Timing only, no asserts on it: 512×512 at 4×4 in release (128×128 in debug builds).
#[test]
fn timing_512() {
    let size = if cfg!(debug_assertions) { 128 } else { 512 };
    let options = TruthOptions::default();
    let time = |name: &str, eye: &EyeScene| {
        let start = Instant::now();
        let truth = render_truth(eye, &options);
        let s = start.elapsed().as_secs_f64();
        let covered = truth.coverage.iter().filter(|&&c| c > 0.0).count();
        eprintln!(
            "truth {size}×{size} at 4×4, {name}: {s:.2} s on {} threads ({covered} pixels covered)",
            rayon::current_num_threads()
        );
    };
    for count in [1, 16] {
        let scene = parse(&sphere_scene(size, size, 64, count), Path::new("."));
        time(
            &format!("exact sphere, {count} point light(s)"),
            &EyeScene::new(&scene),
        );
    }
    let torus = format!(
        "[image]\nwidth = {size}\nheight = {size}\n[camera]\neye = [0.0, 2.5, 3.0]\n\
         target = [0.0, 0.0, 0.0]\n[[objects]]\nshape = {{ kind = \"torus\" }}\n{}",
        lights(1)
    );
    let scene = parse(&torus, Path::new("."));
    time("exact torus, 1 point light", &EyeScene::new(&scene));
    let models = common::models();
    // The bunny: the largest mesh at hand, for the BVH build time (Reference::new is the
    // eye-space transform plus the BVH).
    let bunny = parse(
        "[camera]\neye = [0.0, 0.1, 0.3]\ntarget = [0.0, 0.1, 0.0]\n[[objects]]\nmesh = \"stanford-bunny.obj\"",
        &models,
    );
    let bunny_eye = EyeScene::new(&bunny);
    let start = Instant::now();
    let r = Reference::new(&bunny_eye);
    let build_ms = start.elapsed().as_secs_f64() * 1e3;
    let triangles: usize = bunny_eye
        .draws
        .iter()
        .map(|d| d.mesh.triangle_count())
        .sum();
    eprintln!("bunny ({triangles} triangles): Reference (BVH) built in {build_ms:.1} ms");
    assert!(r.hit(0.5, 0.5).is_none_or(|h| h.distance > 0.0));

    let scene = teapot_scene(&models, size, size, false);
    let eye = EyeScene::new(&scene);
    let triangles: usize = eye.draws.iter().map(|d| d.mesh.triangle_count()).sum();
    time(
        &format!("teapot mesh ({triangles} triangles), 3 lights"),
        &eye,
    );
}
