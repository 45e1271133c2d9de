//! Generated vertex normals: a crease angle keeps fandisk's sharp edges sharp, the scene's
//! `normals` field reaches the meshes, large meshes stay fast, and the GPU image of creased
//! normals agrees with the f64 reference.

mod common;

use std::time::Instant;

use vkshade::eye::EyeScene;
use vkshade::mesh::{self, generate_normals, Mesh, NormalOptions, NormalSource, Weighting};
use vkshade::shading::ShadingMode;

fn sub(a: [f32; 3], b: [f32; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| f64::from(a[i]) - f64::from(b[i]))
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The largest angle, in degrees, between a corner's normal and its triangle's face normal,
/// over every corner of every non-degenerate triangle.
fn max_corner_deviation_deg(m: &Mesh) -> f64 {
    let mut worst: f64 = 0.0;
    for t in 0..m.triangle_count() {
        let [a, b, c] = m.triangle(t);
        let n = cross(
            sub(m.positions[b], m.positions[a]),
            sub(m.positions[c], m.positions[a]),
        );
        let len = n.iter().map(|x| x * x).sum::<f64>().sqrt();
        if len <= 1e-20 {
            continue;
        }
        for v in [a, b, c] {
            let cos: f64 = (0..3)
                .map(|i| n[i] / len * f64::from(m.normals[v][i]))
                .sum();
            worst = worst.max(cos.clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    worst
}

fn options(weighting: Weighting, crease_deg: Option<f64>) -> NormalOptions {
    NormalOptions {
        source: NormalSource::Generate,
        weighting,
        crease_deg,
    }
}

fn fandisk(options: &NormalOptions) -> Mesh {
    let models = common::models();
    let loaded = mesh::load_obj_with(&models.join("fandisk.obj"), options).expect("fandisk loads");
    assert_eq!(loaded.parts.len(), 1);
    loaded.parts.into_iter().next().unwrap().mesh
}

/// Smoothing across fandisk's sharp edges bends corner normals far from their faces; with a
/// 30° crease each corner averages only its smooth group and stays near its face. Measured: 76.5° smooth (6475 vertices);
/// with the crease 18.3° uniform, 18.0° area, 17.6° angle weighting (7207 vertices). A group
/// may chain faces further apart than the crease, so 30° is no strict bound: 25° leaves margin.
#[test]
fn fandisk_crease_keeps_corner_normals_near_their_faces() {
    let smooth = fandisk(&NormalOptions::default());
    let smooth_deg = max_corner_deviation_deg(&smooth);
    eprintln!(
        "fandisk smooth: {} vertices, max corner-to-face angle {smooth_deg:.1}°",
        smooth.positions.len()
    );
    assert_eq!(smooth.positions.len(), 6475);
    assert!(smooth_deg > 60.0, "smooth normals: {smooth_deg:.1}°");
    for weighting in [Weighting::Uniform, Weighting::Area, Weighting::Angle] {
        let creased = fandisk(&options(weighting, Some(30.0)));
        let creased_deg = max_corner_deviation_deg(&creased);
        eprintln!(
            "fandisk {weighting:?} crease 30°: {} vertices, max corner-to-face angle {creased_deg:.1}°",
            creased.positions.len()
        );
        assert!(creased_deg < 25.0, "{weighting:?}: {creased_deg:.1}°");
        assert_eq!(creased.indices.len(), smooth.indices.len());
        // Every crease vertex is a copy of a file vertex; there are several hundred.
        assert!(
            (7000..7500).contains(&creased.positions.len()),
            "{weighting:?}: {} vertices",
            creased.positions.len()
        );
        assert_eq!(creased.positions[..6475], smooth.positions[..]);
    }
}

/// The teapot's patches repeat the coordinates of their boundary vertices under other indices;
/// generated normals must not tell the copies apart, or the seams show.
#[test]
fn teapot_seams_are_welded() {
    let models = common::models();
    let teapot = mesh::load_obj(&models.join("teapot.obj")).expect("teapot loads");
    let mut duplicates = 0;
    for part in &teapot.parts {
        let m = &part.mesh;
        let mut first = std::collections::HashMap::new();
        for (p, n) in m.positions.iter().zip(&m.normals) {
            let key = p.map(|c| (c + 0.0).to_bits());
            if let Some(other) = first.insert(key, *n) {
                duplicates += 1;
                assert_eq!(other, *n, "copies of {p:?} have different normals");
            }
        }
    }
    assert!(duplicates > 100, "only {duplicates} duplicated positions");
}

/// The scene's `normals` field: shapes keep their exact normals unless asked to generate.
#[test]
fn scene_normals_field_reaches_the_meshes() {
    let scene = |normals: &str| {
        let text = format!(
            "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\n\
             [[objects]]\nshape = {{ kind = \"cube\" }}\n{normals}\n"
        );
        common::scene_from(&text, None).objects[0].parts[0]
            .mesh
            .clone()
    };
    let exact = scene("");
    assert_eq!(exact, mesh::cube(1.0));
    // Only weighting or a crease, without source = "generate": still exact (with a warning).
    assert_eq!(scene("normals = { crease_deg = 30.0 }"), exact);
    assert_eq!(scene("normals = { source = \"file\" }"), exact);

    // Generated with a crease: the cube's faces stay flat (the same mesh, to rounding).
    let creased = scene("normals = { source = \"generate\", crease_deg = 30.0 }");
    assert_eq!(creased.positions, exact.positions);
    assert_eq!(creased.indices, exact.indices);
    for (n, e) in creased.normals.iter().zip(&exact.normals) {
        assert!((0..3).all(|i| (n[i] - e[i]).abs() < 1e-6), "{n:?} vs {e:?}");
    }
    // Generated smooth with angle weighting: the 24 vertices weld into 8 corners, each normal
    // along its corner's diagonal.
    let smooth = scene("normals = { source = \"generate\", weighting = \"angle\" }");
    assert_eq!(smooth.positions.len(), 24);
    for (p, n) in smooth.positions.iter().zip(&smooth.normals) {
        for i in 0..3 {
            let diagonal = p[i].signum() / 3f32.sqrt();
            assert!((n[i] - diagonal).abs() < 1e-6, "{p:?} -> {n:?}");
        }
    }
}

/// An OBJ with normals keeps them unless the scene asks to generate.
#[test]
fn obj_file_normals_win_unless_generated() {
    let models = common::models();
    let scene = |normals: &str| {
        let text = format!(
            "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\n\
             [[objects]]\nmesh = \"suzanne.obj\"\n{normals}\n"
        );
        common::scene_from(&text, Some(&models)).objects[0].parts[0]
            .mesh
            .clone()
    };
    let file = mesh::load_obj(&models.join("suzanne.obj")).unwrap().parts[0]
        .mesh
        .clone();
    assert_eq!(scene(""), file);
    assert_eq!(scene("normals = { weighting = \"area\" }"), file);
    let generated = scene("normals = { source = \"generate\", weighting = \"area\" }");
    assert_eq!(generated.positions, file.positions);
    assert_ne!(generated.normals, file.normals);
}

/// Generation is O(n log n): a hash weld, a counting sort of corners by point and small sorts
/// per vertex fan. Measured in release (2 shared cores): the bunny (69k triangles) 5 ms
/// uniform, 12 ms angle, 21 ms angle with a 30° crease; the 2.1M-triangle sphere 0.45 s,
/// 0.59 s and 1.06 s. The bound only catches a quadratic slip (it would take hours).
#[test]
fn large_meshes_stay_fast() {
    let time = |name: &str, m: &Mesh, weighting: Weighting, crease: Option<f64>| {
        let start = Instant::now();
        let out = generate_normals(&m.positions, &m.indices, weighting, crease);
        let seconds = start.elapsed().as_secs_f64();
        eprintln!(
            "{name}: {} triangles, {weighting:?}, crease {crease:?}: {:.1} ms, {} -> {} vertices",
            m.triangle_count(),
            seconds * 1e3,
            m.positions.len(),
            out.positions.len()
        );
        assert!(seconds < 30.0, "{name}: {seconds:.1} s");
    };
    let bunny = mesh::load_obj(&common::models().join("stanford-bunny.obj")).expect("bunny loads");
    let bunny = &bunny.parts[0].mesh;
    time("bunny", bunny, Weighting::Uniform, None);
    time("bunny", bunny, Weighting::Angle, None);
    time("bunny", bunny, Weighting::Angle, Some(30.0));
    time(
        "sphere",
        &mesh::sphere(1024, 1024),
        Weighting::Angle,
        Some(30.0),
    );
}

/// Fandisk from its grooved side (as assets/gallery/fandisk.toml), lit by two lights, with
/// `normals` as given.
fn fandisk_scene(normals: &str) -> String {
    format!(
        r#"
[image]
width = 200
height = 150
[camera]
eye = [4.9, 20.3, -6.4]
target = [2.4, 15.2, -1.3]
far = 100.0
[[objects]]
mesh = "fandisk.obj"
{normals}
material = {{ ka = [0.2, 0.2, 0.2], kd = [0.75, 0.62, 0.48], ks = [0.6, 0.6, 0.6], shininess = 40.0 }}
[[lights]]
kind = "directional"
direction = [-0.4, -0.6, 0.7]
diffuse = [0.7, 0.7, 0.7]
specular = [0.5, 0.5, 0.5]
[[lights]]
kind = "point"
position = [8.3, 22.0, -3.6]
diffuse = [0.5, 0.5, 0.5]
specular = [0.8, 0.8, 0.8]
"#
    )
}

/// Phong shading of creased normals on the GPU agrees with the f64 reference (within 1/1024,
/// as tests/reference_agreement.rs), under validation; and differs visibly from smooth normals.
#[test]
fn fandisk_with_crease_normals_agrees_with_reference() {
    let models = common::models();
    let ctx = common::context();
    let render = |normals: &str, name: &str| {
        let scene = common::scene_from(&fandisk_scene(normals), Some(&models));
        let frame = common::render_with(&ctx, &scene, &[ShadingMode::Phong]).remove(0);
        common::save(&frame, name);
        let (coverage, mean) = common::coverage_and_mean(&frame);
        assert_eq!(frame.non_finite_count(), 0, "{name}");
        assert!(coverage > 0.2, "{name}: covers only {coverage:.3}");
        assert!(mean > 0.05, "{name}: black (mean {mean:.3})");
        (scene, frame)
    };
    let crease = r#"normals = { weighting = "angle", crease_deg = 30.0 }"#;
    let (scene, creased) = render(crease, "normals-fandisk-crease");
    let a = common::assert_agrees(
        &EyeScene::new(&scene),
        &creased,
        ShadingMode::Phong,
        3,
        1.0 / 1024.0,
        "normals-fandisk-crease",
    );
    eprintln!(
        "fandisk crease: {} pixels compared, max error {:.2e}",
        a.compared, a.max_error
    );
    assert!(a.compared >= 200, "only {} pixels compared", a.compared);

    let (_, smooth) = render("", "normals-fandisk-smooth");
    let changed = creased
        .pixels
        .iter()
        .zip(&smooth.pixels)
        .filter(|(c, s)| (0..3).any(|i| (c[i] - s[i]).abs() > 8.0 / 255.0))
        .count();
    eprintln!("fandisk: {changed} pixels differ by > 8/255 between crease and smooth");
    assert!(changed > 500, "the crease changed only {changed} pixels");
}
