//! Generated vertex normals: a crease angle keeps fandisk's sharp edges sharp, the scene's
//! `normals` field reaches the meshes, large meshes stay fast, and the GPU image of creased
//! normals agrees with the f64 reference.

mod common;

use std::time::Instant;

use vkshade::eye::EyeScene;
use vkshade::mesh::{
    self, generate_normals, Generation, Mesh, NormalOptions, NormalSource, Weighting,
};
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
        weld: None,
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

/// The teapot's patches repeat the coordinates of their boundary vertices under other vertex
/// numbers. With `weld`, generated normals do not tell the copies apart, so the seams do not
/// show; by default (the file's own numbers, as GL) the copies differ at most seams.
#[test]
fn teapot_seams_are_welded_when_asked() {
    let models = common::models();
    // Copies of one position and whether their normals agree: (copies, copies that differ).
    let copies = |normals: &NormalOptions| {
        let teapot = mesh::load_obj_with(&models.join("teapot.obj"), normals).expect("teapot");
        let (mut duplicates, mut differ) = (0, 0);
        for part in &teapot.parts {
            let m = &part.mesh;
            let mut first = std::collections::HashMap::new();
            for (p, n) in m.positions.iter().zip(&m.normals) {
                let key = p.map(|c| (c + 0.0).to_bits());
                if let Some(other) = first.insert(key, *n) {
                    duplicates += 1;
                    differ += usize::from(other != *n);
                }
            }
        }
        (duplicates, differ)
    };
    let welded = NormalOptions {
        weld: Some(true),
        ..NormalOptions::default()
    };
    let (duplicates, differ) = copies(&welded);
    assert!(duplicates > 100, "only {duplicates} duplicated positions");
    assert_eq!(differ, 0, "welded copies have different normals");
    let (duplicates, differ) = copies(&NormalOptions::default());
    assert!(duplicates > 100, "only {duplicates} duplicated positions");
    assert!(
        differ > duplicates / 2,
        "unwelded: only {differ} of {duplicates} copies differ"
    );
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
        let generation = Generation {
            weighting,
            crease_deg: crease,
            weld: true,
        };
        let out = generate_normals(&m.positions, &m.indices, &[], &generation);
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

// ---- hand-derived normals: one generation per file, welding, polygons -----------------------

/// `files` (name, text) written into a fresh folder, which is returned with the folder guard.
fn folder_with(files: &[(&str, &str)]) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().expect("temp folder");
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).expect("write test file");
    }
    let path = dir.path().to_owned();
    (dir, path)
}

/// The generated normal at every vertex of every part at `p`.
fn normals_at(obj: &mesh::LoadedObj, p: [f32; 3]) -> Vec<[f32; 3]> {
    let parts = obj.parts.iter().map(|part| &part.mesh);
    parts
        .flat_map(|m| m.positions.iter().zip(&m.normals))
        .filter(|(q, _)| **q == p)
        .map(|(_, n)| *n)
        .collect()
}

fn assert_all_near(found: &[[f32; 3]], expected: [f64; 3], what: &str) {
    assert!(!found.is_empty(), "{what}: no vertex there");
    for n in found {
        let off = (0..3).map(|i| (f64::from(n[i]) - expected[i]).abs());
        assert!(
            off.fold(0.0, f64::max) < 1e-6,
            "{what}: {n:?}, expected {expected:?}"
        );
    }
}

const MATERIALS: &str = "newmtl a\nKd 1 0 0\nnewmtl b\nKd 0 0 1\n";

/// Two triangles folded 90° about the edge v1 = (0,0,0) to v2 = (0,1,0), each in its own
/// material (two parts), sharing the edge's vertex numbers:
///   A = (v1, v2, v3), v3 = (-1,0,0): cross((0,1,0), (-1,0,0)) = (0, 0, 1)
///   B = (v1, v4, v2), v4 = (0,0,-1): cross((0,0,-1), (0,1,0)) = (1, 0, 0)
/// At v1 and v2 the uniform normal is (0,0,1) + (1,0,0) normalised = (1/√2, 0, 1/√2) in both
/// parts; generated part by part (as before), A's copy would be (0,0,1) and B's (1,0,0).
#[test]
fn a_material_boundary_is_no_seam() {
    let obj = "mtllib m.mtl\nv 0 0 0\nv 0 1 0\nv -1 0 0\nv 0 0 -1\n\
               usemtl a\nf 1 2 3\nusemtl b\nf 1 4 2\n";
    let (_guard, dir) = folder_with(&[("m.mtl", MATERIALS), ("fold.obj", obj)]);
    let load = |crease_deg| {
        let options = NormalOptions {
            crease_deg,
            ..NormalOptions::default()
        };
        let loaded = mesh::load_obj_with(&dir.join("fold.obj"), &options).expect("fold loads");
        assert_eq!(loaded.parts.len(), 2, "one part per material");
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        loaded
    };
    let h = 1.0 / 2f64.sqrt();
    let smooth = load(None);
    for v in [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        let found = normals_at(&smooth, v);
        assert_eq!(found.len(), 2, "a copy per part at {v:?}");
        assert_all_near(&found, [h, 0.0, h], "shared edge");
    }
    assert_all_near(
        &normals_at(&smooth, [-1.0, 0.0, 0.0]),
        [0.0, 0.0, 1.0],
        "v3",
    );
    assert_all_near(
        &normals_at(&smooth, [0.0, 0.0, -1.0]),
        [1.0, 0.0, 0.0],
        "v4",
    );

    // The crease angle still splits across parts: 90° ≥ 60°, so each face keeps its own
    // normal; 90° < 120°, so they smooth as without a crease.
    let creased = load(Some(60.0));
    let a = &creased.parts[0].mesh;
    let b = &creased.parts[1].mesh;
    assert_all_near(&a.normals, [0.0, 0.0, 1.0], "A, 60° crease");
    assert_all_near(&b.normals, [1.0, 0.0, 0.0], "B, 60° crease");
    let wide = load(Some(120.0));
    assert_all_near(
        &normals_at(&wide, [0.0, 0.0, 0.0]),
        [h, 0.0, h],
        "120° crease",
    );
}

/// The same fold with B's edge written as its own two `v` lines (v5, v6 at v1's and v2's
/// coordinates), as a file with a deliberate hard edge or a converter's seam does:
///   weld off (an OBJ's default): A's corners (0,0,1), B's (1,0,0), as the file says;
///   weld on: the copies are one point, (1/√2, 0, 1/√2) at all four.
/// The scene file's `weld` reaches the loader the same way.
#[test]
fn weld_joins_equal_coordinates_only_when_asked() {
    let obj = "v 0 0 0\nv 0 1 0\nv -1 0 0\nv 0 0 -1\nv 0 0 0\nv 0 1 0\nf 1 2 3\nf 5 4 6\n";
    let (_guard, dir) = folder_with(&[("split.obj", obj)]);
    let load = |weld| {
        let options = NormalOptions {
            weld,
            ..NormalOptions::default()
        };
        mesh::load_obj_with(&dir.join("split.obj"), &options).expect("split loads")
    };
    let h = 1.0 / 2f64.sqrt();
    for (weld, what) in [(None, "default"), (Some(false), "weld = false")] {
        let m = &load(weld).parts[0].mesh;
        assert_eq!(m.positions.len(), 6, "{what}");
        assert_all_near(&m.normals[..3], [0.0, 0.0, 1.0], what);
        assert_all_near(&m.normals[3..], [1.0, 0.0, 0.0], what);
    }
    let welded = load(Some(true));
    assert_all_near(
        &normals_at(&welded, [0.0, 0.0, 0.0]),
        [h, 0.0, h],
        "welded v1",
    );
    assert_all_near(
        &normals_at(&welded, [0.0, 1.0, 0.0]),
        [h, 0.0, h],
        "welded v2",
    );

    let scene = |normals: &str| {
        let text = format!(
            "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\n\
             [[objects]]\nmesh = \"split.obj\"\n{normals}\n"
        );
        common::scene_from(&text, Some(&dir)).objects[0].parts[0]
            .mesh
            .clone()
    };
    assert_eq!(scene(""), load(None).parts[0].mesh);
    assert_eq!(
        scene("normals = { weld = false }"),
        load(None).parts[0].mesh
    );
    assert_eq!(
        scene("normals = { weld = true }"),
        welded.parts[0].mesh.clone()
    );
}

/// A quad (+z) and a triangle (+x) sharing v1 = (0,0,0):
///   quad v1..v4 = (0,0,0), (1,0,0), (1,1,0), (0,1,0): normal (0,0,1); tobj cuts it into
///     (v1, v2, v3) and (v1, v3, v4), both touching v1;
///   triangle (v1, v5, v6), v5 = (0,0,1), v6 = (0,-1,0): cross((0,0,1), (0,-1,0)) = (1,0,0).
/// Uniform weighting counts polygons: (0,0,1) + (1,0,0) = (1/√2, 0, 1/√2) at v1. Counting
/// triangles would give 2·(0,0,1) + (1,0,0) = (1, 0, 2)/√5 = (0.447, 0, 0.894). Area
/// weighting is what it was: the quad's cross products sum to 2·(0,0,1), the triangle's is
/// (1,0,0), so (1, 0, 2)/√5 there.
#[test]
fn uniform_weighting_counts_a_quad_once() {
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 0 -1 0\nf 1 2 3 4\nf 1 5 6\n";
    let (_guard, dir) = folder_with(&[("quad.obj", obj)]);
    let load = |weighting| {
        let options = NormalOptions {
            weighting,
            ..NormalOptions::default()
        };
        mesh::load_obj_with(&dir.join("quad.obj"), &options).expect("quad loads")
    };
    let h = 1.0 / 2f64.sqrt();
    let s5 = 5f64.sqrt();
    let uniform = load(Weighting::Uniform);
    assert_all_near(
        &normals_at(&uniform, [0.0; 3]),
        [h, 0.0, h],
        "uniform at v1",
    );
    for v in [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]] {
        assert_all_near(&normals_at(&uniform, v), [0.0, 0.0, 1.0], "quad only");
    }
    let area = load(Weighting::Area);
    assert_all_near(
        &normals_at(&area, [0.0; 3]),
        [1.0 / s5, 0.0, 2.0 / s5],
        "area at v1",
    );

    // Through the scene file, rendered under validation: the same normal reaches the GPU's
    // vertices, and the image is lit.
    let text = "[image]\nwidth = 64\nheight = 64\n\
                [camera]\neye = [2, 1, 3]\ntarget = [0.3, 0.3, 0]\n\
                [shading]\nmode = \"gouraud\"\n\
                [[objects]]\nmesh = \"quad.obj\"\n\
                [[lights]]\nkind = \"directional\"\ndirection = [-1, -0.5, -1]\n";
    let scene = common::scene_from(text, Some(&dir));
    let m = &scene.objects[0].parts[0].mesh;
    let at_v1 = m.positions.iter().position(|p| *p == [0.0; 3]).unwrap();
    assert_all_near(&[m.normals[at_v1]], [h, 0.0, h], "scene's v1");
    let frame = common::render(&scene, &[ShadingMode::Gouraud]).remove(0);
    common::save(&frame, "normals-quad-and-triangle");
    let (coverage, mean) = common::coverage_and_mean(&frame);
    assert!(coverage > 0.05 && mean > 0.05, "{coverage} {mean}");
}

/// A UV sphere of radius 1 as OBJ text: poles and rings of shared `v` lines, triangles at the
/// poles and quads between, counter-clockwise outside; with `halves`, the upper half in
/// material `a` and the lower in `b` (two parts meeting at the equator).
fn sphere_obj(stacks: usize, slices: usize, halves: bool) -> String {
    use std::f64::consts::PI;
    use std::fmt::Write;
    let mut s = String::new();
    if halves {
        s.push_str("mtllib m.mtl\n");
    }
    let _ = writeln!(s, "v 0 1 0");
    for i in 1..stacks {
        let t = PI * i as f64 / stacks as f64;
        for j in 0..slices {
            let p = 2.0 * PI * j as f64 / slices as f64;
            let _ = writeln!(
                s,
                "v {:.9} {:.9} {:.9}",
                t.sin() * p.cos(),
                t.cos(),
                -t.sin() * p.sin()
            );
        }
    }
    let _ = writeln!(s, "v 0 -1 0");
    let south = 2 + (stacks - 1) * slices;
    // 1-based number of ring i's vertex j (rings 1..stacks-1).
    let ring = |i: usize, j: usize| 2 + (i - 1) * slices + j % slices;
    for i in 0..stacks {
        if halves && (i == 0 || i == stacks / 2) {
            s.push_str(if i == 0 { "usemtl a\n" } else { "usemtl b\n" });
        }
        for j in 0..slices {
            // Going round in j turns counter-clockwise seen from above (+y).
            let face = match i {
                0 => vec![1, ring(1, j), ring(1, j + 1)],
                i if i == stacks - 1 => vec![ring(i, j), south, ring(i, j + 1)],
                i => vec![
                    ring(i, j),
                    ring(i + 1, j),
                    ring(i + 1, j + 1),
                    ring(i, j + 1),
                ],
            };
            let corners: Vec<String> = face.iter().map(|v| v.to_string()).collect();
            let _ = writeln!(s, "f {}", corners.join(" "));
        }
    }
    s
}

/// A smooth sphere whose halves are two materials (two parts meeting at the equator) shades
/// as the same sphere in one part: one generation over the file, so no crease at the equator.
/// By the sphere's symmetry about y = 0 an equator vertex's normal is horizontal: its y is 0
/// (generated per part, the upper copy would lean up by about half a ring, 5.6°, y ≈ 0.098).
/// Gouraud and Phong, under validation.
#[test]
fn two_material_sphere_renders_as_one() {
    let (_guard, dir) = folder_with(&[
        ("m.mtl", MATERIALS),
        ("one.obj", &sphere_obj(16, 32, false)),
        ("two.obj", &sphere_obj(16, 32, true)),
    ]);
    let scene = |obj: &str| {
        let text = format!(
            "[image]\nwidth = 160\nheight = 160\n\
             [camera]\neye = [0, 0.6, 3.2]\ntarget = [0, 0, 0]\nfov_y_deg = 40.0\n\
             [[objects]]\nmesh = \"{obj}\"\n\
             material = {{ ka = [0.2, 0.2, 0.2], kd = [0.7, 0.55, 0.4], ks = [0.6, 0.6, 0.6], shininess = 30.0 }}\n\
             [[lights]]\nkind = \"directional\"\ndirection = [-0.3, 0.1, -1.0]\n"
        );
        common::scene_from(&text, Some(&dir))
    };
    let (one, two) = (scene("one.obj"), scene("two.obj"));
    assert_eq!(two.objects[0].parts.len(), 2);
    for part in &two.objects[0].parts {
        let m = &part.mesh;
        let equator = m
            .positions
            .iter()
            .zip(&m.normals)
            .filter(|(p, _)| p[1].abs() < 1e-6);
        let mut count = 0;
        for (p, n) in equator {
            assert!(n[1].abs() < 1e-6, "{}: {p:?} -> {n:?}", part.name);
            count += 1;
        }
        assert_eq!(count, 32, "{}: the equator's 32 vertices", part.name);
    }
    let modes = [ShadingMode::Gouraud, ShadingMode::Phong];
    let ctx = common::context();
    let a = common::render_with(&ctx, &one, &modes);
    let b = common::render_with(&ctx, &two, &modes);
    for ((mode, a), b) in modes.iter().zip(&a).zip(&b) {
        common::save(b, &format!("normals-two-material-sphere-{}", mode.name()));
        let (coverage, mean) = common::coverage_and_mean(b);
        assert!(coverage > 0.2 && mean > 0.05, "{coverage} {mean}");
        let d = a.max_difference(b);
        assert!(d < 1e-5, "{}: one part and two differ by {d}", mode.name());
    }
}

/// The teapot welded and as its file says, both rendered validation-clean in Phong and each
/// agreeing with the f64 reference; they differ only near the patch seams (a few percent of
/// the covered pixels by more than 4/255).
#[test]
fn teapot_weld_on_and_off_render() {
    let models = common::models();
    let ctx = common::context();
    let render = |weld: bool| {
        let text = format!(
            "[image]\nwidth = 200\nheight = 150\n\
             [camera]\neye = [0, 5, 9]\ntarget = [0.2, 1.4, 0]\nfar = 50.0\n\
             [[objects]]\nmesh = \"teapot.obj\"\nnormals = {{ weld = {weld} }}\n\
             material = {{ ka = [0.2, 0.2, 0.2], kd = [0.8, 0.35, 0.2], ks = [0.6, 0.6, 0.6], shininess = 40.0 }}\n\
             [[lights]]\nkind = \"point\"\nposition = [3, 4, 3]\n"
        );
        let scene = common::scene_from(&text, Some(&models));
        let name = format!("normals-teapot-weld-{weld}");
        let frame = common::render_with(&ctx, &scene, &[ShadingMode::Phong]).remove(0);
        common::save(&frame, &name);
        let eye = EyeScene::new(&scene);
        common::assert_agrees(&eye, &frame, ShadingMode::Phong, 3, 1.0 / 1024.0, &name);
        frame
    };
    let (welded, split) = (render(true), render(false));
    let covered = welded.pixels.iter().filter(|p| p[3] > 0.5).count();
    let changed = welded
        .pixels
        .iter()
        .zip(&split.pixels)
        .filter(|(a, b)| (0..3).any(|i| (a[i] - b[i]).abs() > 4.0 / 255.0))
        .count();
    eprintln!(
        "teapot: {changed} of {covered} covered pixels differ by > 4/255 between weld on and off"
    );
    assert!(changed > 50, "weld changed only {changed} pixels");
    assert!(
        changed < covered / 5,
        "weld changed {changed} of {covered} pixels"
    );
}
